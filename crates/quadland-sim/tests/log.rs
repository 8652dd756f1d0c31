//! The MCAP logger: round trip through the mcap crate's reader, schemas vs structs,
//! metadata and attachment, recovery of an unfinished file.

use quadland_sim::log::{
    ControlMsg, EstimateMsg, LogMessage, LogMeta, LogOptions, Logger, METADATA_NAME, ModeMsg,
    ReferenceMsg, SCENARIO_ATTACHMENT, SensorsMsg, TOPICS, TruthMsg, read_log, read_log_info,
    recover_log, to_columns, to_nanos,
};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("quadland-sim-{}-{name}.mcap", std::process::id()))
}

fn truth(k: usize) -> TruthMsg {
    let t = k as f64 * 0.02;
    TruthMsg {
        t,
        z: 3.0 - t,
        z_dot: -1.0,
        zd: 0.1 * t.sin(),
        zd_dot: 0.1 * t.cos(),
        contact: k > 40,
    }
}

fn sensors(k: usize) -> SensorsMsg {
    SensorsMsg {
        t: k as f64 * 0.02,
        rel_distance: (k % 3 != 0).then_some(2.5),
        accel: -0.1,
    }
}

fn estimate() -> EstimateMsg {
    EstimateMsg {
        t: 0.5,
        x: [1.0, -0.5, 0.05, 0.08, 1.88],
        p_diag: [1e-4, 1e-3, 1e-4, 1e-4, 1e-2],
        nis: Some(0.7),
        z: 1.0,
        z_dot: -0.5,
        zd: 0.05,
        zd_dot: 0.15,
        zd_ddot: -0.18,
    }
}

fn reference() -> ReferenceMsg {
    ReferenceMsg {
        t: 0.5,
        z: 1.1,
        z_dot: -0.6,
        z_ddot: -2.0,
        phase: "accelerate".into(),
    }
}

fn control() -> ControlMsg {
    ControlMsg {
        t: 0.5,
        u: 4.2,
        theta_hat: 0.45,
        w1: 0.01,
        w2: -0.02,
        saturated: false,
    }
}

fn mode() -> ModeMsg {
    ModeMsg {
        t: 0.5,
        mode: "land".into(),
        reason: "estimate consistent".into(),
    }
}

const SCENARIO: &str = "name = \"paper-vi-d\"\n[platform]\nkind = \"still\"\n";

fn write_small(path: &PathBuf) -> u64 {
    let meta = LogMeta {
        scenario: "paper-vi-d".into(),
        seed: 42,
        scenario_toml: Some(SCENARIO.into()),
        extra: BTreeMap::from([("controller".to_string(), "arc".to_string())]),
    };
    let mut log = Logger::create(path, &meta).unwrap();
    for k in 0..100 {
        log.write(&truth(k)).unwrap();
        log.write(&sensors(k)).unwrap();
    }
    log.write(&estimate()).unwrap();
    log.write(&reference()).unwrap();
    log.write(&control()).unwrap();
    log.write(&mode()).unwrap();
    let summary = log.finish().unwrap();
    assert_eq!(summary.messages, 204);
    summary.messages
}

#[test]
fn round_trip_through_the_mcap_reader() {
    let path = tmp("roundtrip");
    write_small(&path);
    let buf = std::fs::read(&path).unwrap();

    // Summary: six channels with JSON encoding and a jsonschema schema each.
    let summary = mcap::Summary::read(&buf)
        .unwrap()
        .expect("finished file has a summary");
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 204);
    assert_eq!(stats.channel_count, 6);
    assert_eq!(stats.schema_count, 6);
    assert_eq!(stats.metadata_count, 1);
    assert_eq!(stats.attachment_count, 1);
    assert!(stats.chunk_count >= 1);
    assert_eq!(stats.message_end_time, to_nanos(1.98).unwrap());
    let mut counts = BTreeMap::new();
    for (id, ch) in &summary.channels {
        assert_eq!(ch.message_encoding, "json");
        let schema = ch.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let (_, name, text) = TOPICS.iter().find(|(t, _, _)| *t == ch.topic).unwrap();
        assert_eq!(schema.name, *name);
        assert_eq!(&schema.data[..], text.as_bytes());
        counts.insert(ch.topic.clone(), stats.channel_message_counts[id]);
    }
    let want: BTreeMap<String, u64> = [
        ("/truth", 100),
        ("/sensors", 100),
        ("/estimate", 1),
        ("/reference", 1),
        ("/control", 1),
        ("/mode", 1),
    ]
    .into_iter()
    .map(|(t, n)| (t.to_string(), n))
    .collect();
    assert_eq!(counts, want);

    // Messages: time stamps in ns from sim time, payloads decode to what was written.
    let mut truths = Vec::new();
    for msg in mcap::MessageStream::new(&buf).unwrap() {
        let msg = msg.unwrap();
        assert_eq!(msg.log_time, msg.publish_time);
        if msg.channel.topic == "/truth" {
            let m: TruthMsg = serde_json::from_slice(&msg.data).unwrap();
            assert_eq!(msg.log_time, to_nanos(m.t).unwrap());
            assert_eq!(msg.sequence as usize, truths.len() + 1);
            truths.push(m);
        }
    }
    assert_eq!(truths, (0..100).map(truth).collect::<Vec<_>>());

    // Metadata and attachment.
    let idx = summary
        .metadata_indexes
        .iter()
        .find(|i| i.name == METADATA_NAME)
        .unwrap();
    let md = mcap::read::metadata(&buf, idx).unwrap().metadata;
    assert_eq!(md["scenario"], "paper-vi-d");
    assert_eq!(md["seed"], "42");
    assert_eq!(md["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(md["controller"], "arc");
    let att = mcap::read::attachment(&buf, &summary.attachment_indexes[0]).unwrap();
    assert_eq!(att.name, SCENARIO_ATTACHMENT);
    assert_eq!(&att.data[..], SCENARIO.as_bytes());

    // The crate's own readers agree.
    let topics = read_log(&path).unwrap();
    assert_eq!(topics["/sensors"].len(), 100);
    assert_eq!(topics["/sensors"][0]["rel_distance"], Value::Null);
    let back: Vec<SensorsMsg> = topics["/sensors"]
        .iter()
        .map(|v| serde_json::from_value(v.clone()).unwrap())
        .collect();
    assert_eq!(back, (0..100).map(sensors).collect::<Vec<_>>());
    let e: EstimateMsg = serde_json::from_value(topics["/estimate"][0].clone()).unwrap();
    assert_eq!(e, estimate());
    let cols = to_columns(&topics);
    assert_eq!(cols["/truth"]["z"].len(), 100);
    assert_eq!(cols["/truth"]["contact"][41], Value::Bool(true));
    let info = read_log_info(&path).unwrap();
    assert_eq!(info.metadata["seed"], "42");
    assert_eq!(info.attachments[SCENARIO_ATTACHMENT], SCENARIO.as_bytes());
    std::fs::remove_file(&path).unwrap();
}

fn json_type_ok(ty: &Value, v: &Value) -> bool {
    let one = |t: &str| match t {
        "number" => v.is_number(),
        "boolean" => v.is_boolean(),
        "string" => v.is_string(),
        "null" => v.is_null(),
        "array" => v.is_array(),
        "object" => v.is_object(),
        _ => false,
    };
    match ty {
        Value::String(t) => one(t),
        Value::Array(ts) => ts.iter().any(|t| t.as_str().is_some_and(one)),
        _ => false,
    }
}

fn check_against_schema<M: LogMessage>(msg: &M) {
    let schema: Value = serde_json::from_str(M::SCHEMA).expect("schema is JSON");
    assert_eq!(schema["title"], M::SCHEMA_NAME);
    let value = serde_json::to_value(msg).unwrap();
    let obj = value.as_object().unwrap();
    let props = schema["properties"].as_object().unwrap();
    let keys: BTreeSet<&String> = obj.keys().collect();
    assert_eq!(
        keys,
        props.keys().collect(),
        "{}: struct fields vs schema properties",
        M::TOPIC
    );
    let required: BTreeSet<&str> = schema["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        required,
        obj.keys().map(String::as_str).collect(),
        "{}: required",
        M::TOPIC
    );
    for (k, v) in obj {
        let p = &props[k];
        assert!(
            json_type_ok(&p["type"], v),
            "{}.{k}: {v} is not {}",
            M::TOPIC,
            p["type"]
        );
        if let (Some(items), Some(arr)) = (p.get("items"), v.as_array()) {
            assert!(arr.iter().all(|x| json_type_ok(&items["type"], x)));
            assert_eq!(arr.len() as u64, p["minItems"].as_u64().unwrap());
        }
        if let Some(allowed) = p.get("enum").and_then(Value::as_array) {
            assert!(allowed.contains(v), "{}.{k} = {v} not in enum", M::TOPIC);
        }
    }
}

#[test]
fn messages_match_their_schemas() {
    check_against_schema(&truth(1));
    check_against_schema(&sensors(1));
    check_against_schema(&sensors(0)); // rel_distance = null
    check_against_schema(&estimate());
    check_against_schema(&EstimateMsg {
        nis: None,
        ..estimate()
    });
    check_against_schema(&reference());
    check_against_schema(&control());
    check_against_schema(&mode());
    // Every Phase of the core is allowed by the /reference schema.
    use quadland_core::Phase;
    for phase in [
        Phase::Accelerate,
        Phase::Coast,
        Phase::Decelerate,
        Phase::Landed,
        Phase::Hold,
    ] {
        check_against_schema(&ReferenceMsg {
            phase: phase.as_str().into(),
            ..reference()
        });
    }
}

#[test]
fn an_unfinished_log_is_recoverable_up_to_the_last_flush() {
    let path = tmp("unfinished");
    let copy = tmp("unfinished-copy");
    let opts = LogOptions {
        chunk_size: 4096,
        ..LogOptions::default()
    };
    let mut log = Logger::create_with_options(&path, &LogMeta::new("cut", 1), &opts).unwrap();
    for k in 0..500 {
        log.write(&truth(k)).unwrap();
    }
    log.flush().unwrap();
    // Snapshot the file as a crash would leave it, then go on and finish.
    std::fs::copy(&path, &copy).unwrap();
    for k in 500..600 {
        log.write(&truth(k)).unwrap();
    }
    log.finish().unwrap();

    assert!(
        read_log(&copy).is_err(),
        "a file without footer is not a finished log"
    );
    let (topics, whole) = recover_log(&copy).unwrap();
    assert!(!whole);
    assert_eq!(topics["/truth"].len(), 500);
    let (topics, whole) = recover_log(&path).unwrap();
    assert!(whole);
    assert_eq!(topics["/truth"].len(), 600);
    std::fs::remove_file(&path).unwrap();
    std::fs::remove_file(&copy).unwrap();
}

#[test]
fn bad_time_stamps_are_refused() {
    assert!(to_nanos(-0.1).is_err() && to_nanos(f64::NAN).is_err());
    assert_eq!(to_nanos(1.5).unwrap(), 1_500_000_000);
    let path = tmp("badtime");
    let mut log = Logger::create(&path, &LogMeta::new("bad", 0)).unwrap();
    assert!(
        log.write(&TruthMsg {
            t: -1.0,
            ..truth(0)
        })
        .is_err()
    );
    assert_eq!(log.message_count(), 0);
    log.finish().unwrap();
    std::fs::remove_file(&path).unwrap();
}
