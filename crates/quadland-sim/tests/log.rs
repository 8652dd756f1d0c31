//! The MCAP logger: round trip through the mcap crate's reader, schemas vs structs,
//! metadata and attachment, recovery of an unfinished file.

use quadland_sim::log::{
    ControlMsg, EstimateMsg, LogFormat, LogMessage, LogMeta, LogOptions, Logger, METADATA_NAME,
    ModeMsg, ReferenceMsg, SCENARIO_ATTACHMENT, SensorsMsg, TOPICS, TruthMsg, proto_fields,
    read_log, read_log_info, recover_log, to_columns, to_nanos,
};
use quadland_sim::log_proto::{ProtoMessage, decode_to_json};
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("quadland-sim-{}-{name}.mcap", std::process::id()))
}

/// A message's payload as JSON, through its channel's encoding: JSON as written, protobuf
/// through the crate's decoder of its `quadland` schema; `None` for the 3-D scene topics.
fn decode(msg: &mcap::Message<'_>) -> Option<Value> {
    match msg.channel.message_encoding.as_str() {
        "json" => Some(serde_json::from_slice(&msg.data).unwrap()),
        "protobuf" => {
            let fields = proto_fields(&msg.channel.schema.as_ref()?.name)?;
            Some(decode_to_json(fields, &msg.data).unwrap())
        }
        other => panic!("encoding {other}"),
    }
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
        rel: Some(0.95),
        rel_dot: Some(-0.65),
        rel_sigma_dot: Some(0.03),
        rel_jerk_gain: Some(1.0),
        rel_noise_scale: Some(0.4),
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

/// Messages `write_small` writes beside its 204: in a protobuf log the scene update and a
/// frame transform per truth (100, 20 ms apart: each one is due,
/// `log_scene::TF_PERIOD_NS`); the reference comes at t = 0.5 s, when a truth has just
/// written the transforms, so it waits for the next truth's.
fn scene_messages(format: LogFormat) -> u64 {
    match format {
        LogFormat::Json => 0,
        LogFormat::Protobuf => 1 + 100,
    }
}

fn write_small(path: &PathBuf, format: LogFormat) -> u64 {
    let meta = LogMeta {
        scenario: "paper-vi-d".into(),
        seed: 42,
        scenario_toml: Some(SCENARIO.into()),
        extra: BTreeMap::from([("controller".to_string(), "arc".to_string())]),
    };
    let opts = LogOptions {
        format,
        ..LogOptions::default()
    };
    let mut log = Logger::create_with_options(path, &meta, &opts).unwrap();
    for k in 0..100 {
        log.write(&truth(k)).unwrap();
        log.write(&sensors(k)).unwrap();
    }
    log.write(&estimate()).unwrap();
    log.write(&reference()).unwrap();
    log.write(&control()).unwrap();
    log.write(&mode()).unwrap();
    let summary = log.finish().unwrap();
    assert_eq!(summary.messages, 204 + scene_messages(format));
    summary.messages
}

#[test]
fn round_trip_through_the_mcap_reader_json() {
    round_trip_through_the_mcap_reader(LogFormat::Json);
}

#[test]
fn round_trip_through_the_mcap_reader_protobuf() {
    round_trip_through_the_mcap_reader(LogFormat::Protobuf);
}

fn round_trip_through_the_mcap_reader(format: LogFormat) {
    let path = tmp(&format!("roundtrip-{format:?}"));
    write_small(&path, format);
    let buf = std::fs::read(&path).unwrap();

    // Summary: six quadland channels, each with its schema (JSON: jsonschema; protobuf: a
    // FileDescriptorSet of `quadland.<Name>`), and in protobuf the two scene channels with
    // Foxglove's schemas.
    let summary = mcap::Summary::read(&buf)
        .unwrap()
        .expect("finished file has a summary");
    let stats = summary.stats.as_ref().unwrap();
    let scene = scene_messages(format);
    let scene_channels = if scene > 0 { 2 } else { 0 };
    assert_eq!(stats.message_count, 204 + scene);
    assert_eq!(stats.channel_count, 6 + scene_channels);
    assert_eq!(u32::from(stats.schema_count), 6 + scene_channels);
    assert_eq!(stats.metadata_count, 1);
    assert_eq!(stats.attachment_count, 1);
    assert!(stats.chunk_count >= 1);
    assert_eq!(stats.message_end_time, to_nanos(1.98).unwrap());
    let mut counts = BTreeMap::new();
    for (id, ch) in &summary.channels {
        let schema = ch.schema.as_ref().unwrap();
        counts.insert(ch.topic.clone(), stats.channel_message_counts[id]);
        match (format, ch.topic.as_str()) {
            (LogFormat::Protobuf, "/tf") => {
                assert_eq!(schema.name, "foxglove.FrameTransforms");
                continue;
            }
            (LogFormat::Protobuf, "/scene") => {
                assert_eq!(schema.name, "foxglove.SceneUpdate");
                continue;
            }
            _ => {}
        }
        let (_, name, text) = TOPICS.iter().find(|(t, _, _)| *t == ch.topic).unwrap();
        assert_eq!(schema.name, *name);
        match format {
            LogFormat::Json => {
                assert_eq!(ch.message_encoding, "json");
                assert_eq!(schema.encoding, "jsonschema");
                assert_eq!(&schema.data[..], text.as_bytes());
            }
            LogFormat::Protobuf => {
                assert_eq!(ch.message_encoding, "protobuf");
                assert_eq!(schema.encoding, "protobuf");
                let set =
                    <prost_types::FileDescriptorSet as prost::Message>::decode(&schema.data[..])
                        .unwrap();
                let file = &set.file[0];
                let full = format!("{}.{}", file.package(), file.message_type[0].name());
                assert_eq!(full, *name);
            }
        }
    }
    let mut want: BTreeMap<String, u64> = [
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
    if scene > 0 {
        want.insert("/tf".into(), 100);
        want.insert("/scene".into(), 1);
    }
    assert_eq!(counts, want);

    // Messages: time stamps in ns from sim time, payloads decode to what was written.
    let mut truths = Vec::new();
    for msg in mcap::MessageStream::new(&buf).unwrap() {
        let msg = msg.unwrap();
        assert_eq!(msg.log_time, msg.publish_time);
        if msg.channel.topic == "/truth" {
            let m: TruthMsg = serde_json::from_value(decode(&msg).unwrap()).unwrap();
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
        rel: None,
        rel_dot: None,
        rel_sigma_dot: None,
        rel_jerk_gain: None,
        rel_noise_scale: None,
        ..estimate()
    });
    check_against_schema(&reference());
    check_against_schema(&control());
    check_against_schema(&mode());
    // Every Phase of the core (the simulator's list `PHASES`, checked exhaustive against
    // the core's enum by `all_phase_names`) is allowed by the /reference schema.
    assert_eq!(all_phase_names().len(), PHASES.len());
    for phase in PHASES {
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
    let before = log.message_count();
    assert!(
        log.write(&TruthMsg {
            t: -1.0,
            ..truth(0)
        })
        .is_err()
    );
    assert_eq!(log.message_count(), before);
    log.finish().unwrap();
    std::fs::remove_file(&path).unwrap();
}

// ---------------------------------------------------------------------------------------
// Round trip of a simulated run: every field of every topic read back from the MCAP file
// and compared, sample by sample, with the run.
//
// Oracle. `simulate` returns the run's arrays (`Trace`); the trace does not hold every
// logged field (the UKF state x and diag P, ẑ̈_d, `saturated`, `contact`, the mode-change
// reasons), so the test also replays the run with the crate's public parts (plant,
// platform, sensors, controller: the loop of `simulate::run_loop`) and keeps each step's
// truth, reading and `StepRecord`. First the replay must reproduce every column of the
// trace bit for bit (so it *is* the run), then the log must equal the replay field by
// field.
//
// Exactness. The messages are f64 written through serde_json, which prints the shortest
// decimal that parses back to the same f64 (ryu), and parses decimals correctly rounded
// with its `float_roundtrip` feature, which quadland-sim's Cargo.toml enables (without it
// the parser is best-effort and can be one ULP off). So a finite f64 round-trips bit for
// bit (17 significant digits at most; -0.0 stays -0.0; subnormals too, see
// `any_finite_f64_round_trips_bit_for_bit`): the comparison is `to_bits` equality, no
// tolerance. Non-finite values: JSON has none, serde_json writes NaN/±∞ as `null`; so a
// non-finite run value must read back as `null`, and an `Option` field's `None` (no range
// sample, no innovation) as `null` too. The documented encodings of the recorder are
// checked as such: x and diag P are 0 where the run has NaN/∞ or no UKF yet (fixed-size
// arrays, `fin`), /control's θ̂, w1, w2 are 0 and `saturated` false on steps without ARC
// output. Log and publish times must be `to_nanos(t)` of the message's own t.
// ---------------------------------------------------------------------------------------

use quadland_core::{Mode, Phase, PlatformMotion};
use quadland_sim::controller::{self, StepRecord};
use quadland_sim::scenario::DEFAULT_SCENARIO;
use quadland_sim::{
    MODES, PHASES, Plant, PlantState, Platform, Scenario, SensorReading, Sensors, Trace, mode_code,
    phase_code, simulate,
};

/// One control period of the replayed run.
struct Step {
    t: f64,
    truth: PlantState,
    motion: PlatformMotion<f64>,
    reading: SensorReading,
    rec: StepRecord,
}

/// The loop of `simulate`: same order of calls, same stop rule (0.5 s after `Off`).
fn replay(sc: &Scenario, seed: u64) -> Vec<Step> {
    let dt = sc.control_dt;
    let platform = Platform::new(&sc.platform, seed).unwrap();
    let mut plant = Plant::new(sc.plant).unwrap();
    let mut sensors = Sensors::new(&sc.sensors, seed).unwrap();
    let mut ctl = controller::for_scenario(sc).unwrap();
    let mut requested = false;
    let mut off_since = None::<f64>;
    let mut steps = Vec::new();
    for k in 0..(sc.duration / dt).ceil() as usize {
        let t = k as f64 * dt;
        let s = plant.state();
        let m = platform.motion(t);
        let rd = sensors.update(t, s.z - m.zd, plant.acceleration()).unwrap();
        if !requested && t >= sc.land_request_at {
            requested = true;
            ctl.request_landing();
        }
        let rec = ctl.step(dt, rd.accel, rd.rel_distance).unwrap();
        plant.step(dt, rec.thrust, &platform, t).unwrap();
        let off = rec.mode == Mode::Off;
        steps.push(Step {
            t,
            truth: s,
            motion: m,
            reading: rd,
            rec,
        });
        if off && t - *off_since.get_or_insert(t) >= 0.5 {
            break;
        }
    }
    steps
}

/// The trace columns of the replay, by the recorder's documented rules (NaN where the UKF
/// did not run / no ARC output / no innovation / no sample).
fn replay_columns(steps: &[Step]) -> Vec<(&'static str, Vec<f64>)> {
    let nan = f64::NAN;
    let col = |f: &dyn Fn(&Step) -> f64| steps.iter().map(f).collect::<Vec<f64>>();
    let ready = |s: &Step, v: f64| if s.rec.estimate.ready { v } else { nan };
    vec![
        ("t", col(&|s| s.t)),
        ("z", col(&|s| s.truth.z)),
        ("z_dot", col(&|s| s.truth.z_dot)),
        ("zd", col(&|s| s.motion.zd)),
        ("zd_dot", col(&|s| s.motion.zd_dot)),
        ("z_hat", col(&|s| s.rec.estimate.z)),
        ("z_dot_hat", col(&|s| s.rec.estimate.z_dot)),
        ("zd_hat", col(&|s| ready(s, s.rec.estimate.zd))),
        ("zd_dot_hat", col(&|s| ready(s, s.rec.estimate.zd_dot))),
        ("omega_hat", col(&|s| ready(s, s.rec.estimate.omega))),
        ("rel_hat", col(&|s| s.rec.estimate.rel)),
        ("rel_dot_hat", col(&|s| s.rec.estimate.rel_dot)),
        ("z_ref", col(&|s| s.rec.reference.z)),
        ("z_ref_dot", col(&|s| s.rec.reference.z_dot)),
        ("z_ref_ddot", col(&|s| s.rec.reference.z_ddot)),
        ("u", col(&|s| s.rec.thrust)),
        (
            "theta_hat",
            col(&|s| s.rec.control.map_or(nan, |c| c.theta_hat)),
        ),
        ("w1", col(&|s| s.rec.control.map_or(nan, |c| c.w1))),
        ("w2", col(&|s| s.rec.control.map_or(nan, |c| c.w2))),
        ("nis", col(&|s| s.rec.nis.unwrap_or(nan))),
        ("mode", col(&|s| mode_code(s.rec.mode))),
        ("phase", col(&|s| phase_code(s.rec.reference.phase))),
        (
            "rel_distance",
            col(&|s| s.reading.rel_distance.unwrap_or(nan)),
        ),
        ("accel_meas", col(&|s| s.reading.accel)),
    ]
}

/// Same f64, bit for bit (NaN equals NaN: the trace's "absent" marker).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn assert_replay_is_the_run(trace: &Trace, steps: &[Step]) {
    let want = trace.columns();
    let got = replay_columns(steps);
    assert_eq!(
        want.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
        got.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
        "the replay covers every trace column"
    );
    for ((name, w), (_, g)) in want.iter().zip(&got) {
        assert_eq!(w.len(), g.len(), "{name}: length");
        for (k, (a, b)) in w.iter().zip(g).enumerate() {
            assert!(same(*a, *b), "{name}[{k}]: trace {a} vs replay {b}");
        }
    }
}

/// A logged value the run expects: a number (f64 of the run), a bool or a string.
#[derive(Debug, Clone, PartialEq)]
enum Want {
    Num(f64),
    Opt(Option<f64>),
    Bool(bool),
    Str(String),
}

/// The messages the log must hold for `steps`, topic → (log time, fields) in order.
type Expected = BTreeMap<&'static str, Vec<Vec<(&'static str, Want)>>>;

fn fin(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

fn expected(steps: &[Step]) -> Expected {
    use Want::{Bool, Num, Opt, Str};
    let mut out = Expected::new();
    for s in steps {
        let (e, r, t) = (&s.rec.estimate, &s.rec.reference, s.t);
        if let Some(c) = &s.rec.change {
            out.entry("/mode").or_default().push(vec![
                ("t", Num(t)),
                ("mode", Str(c.to.as_str().into())),
                ("reason", Str(c.reason.clone())),
            ]);
        }
        let (x, p) = e.state.unwrap_or(([f64::NAN; 5], [f64::NAN; 5]));
        let mut est = vec![("t", Num(t))];
        const X: [&str; 5] = ["x[0]", "x[1]", "x[2]", "x[3]", "x[4]"];
        const P: [&str; 5] = [
            "p_diag[0]",
            "p_diag[1]",
            "p_diag[2]",
            "p_diag[3]",
            "p_diag[4]",
        ];
        est.extend(X.iter().zip(x).map(|(n, v)| (*n, Num(fin(v)))));
        est.extend(P.iter().zip(p).map(|(n, v)| (*n, Num(fin(v)))));
        est.extend([
            ("nis", Opt(s.rec.nis)),
            ("z", Num(e.z)),
            ("z_dot", Num(e.z_dot)),
            ("zd", Num(e.zd)),
            ("zd_dot", Num(e.zd_dot)),
            ("zd_ddot", Num(e.zd_ddot)),
            ("rel", Opt(e.rel.is_finite().then_some(e.rel))),
            ("rel_dot", Opt(e.rel_dot.is_finite().then_some(e.rel_dot))),
            (
                "rel_sigma_dot",
                Opt(e.rel_sigma_dot.is_finite().then_some(e.rel_sigma_dot)),
            ),
            (
                "rel_jerk_gain",
                Opt(e.rel_jerk_gain.is_finite().then_some(e.rel_jerk_gain)),
            ),
            (
                "rel_noise_scale",
                Opt(e.rel_noise_scale.is_finite().then_some(e.rel_noise_scale)),
            ),
        ]);
        out.entry("/estimate").or_default().push(est);
        out.entry("/reference").or_default().push(vec![
            ("t", Num(t)),
            ("z", Num(r.z)),
            ("z_dot", Num(r.z_dot)),
            ("z_ddot", Num(r.z_ddot)),
            ("phase", Str(r.phase.as_str().into())),
        ]);
        let c = s.rec.control;
        out.entry("/control").or_default().push(vec![
            ("t", Num(t)),
            ("u", Num(s.rec.thrust)),
            ("theta_hat", Num(c.map_or(0.0, |c| c.theta_hat))),
            ("w1", Num(c.map_or(0.0, |c| c.w1))),
            ("w2", Num(c.map_or(0.0, |c| c.w2))),
            ("saturated", Bool(c.is_some_and(|c| c.saturated))),
        ]);
        out.entry("/truth").or_default().push(vec![
            ("t", Num(t)),
            ("z", Num(s.truth.z)),
            ("z_dot", Num(s.truth.z_dot)),
            ("zd", Num(s.motion.zd)),
            ("zd_dot", Num(s.motion.zd_dot)),
            ("contact", Bool(s.truth.landed)),
        ]);
        out.entry("/sensors").or_default().push(vec![
            ("t", Num(t)),
            ("rel_distance", Opt(s.reading.rel_distance)),
            ("accel", Num(s.reading.accel)),
        ]);
    }
    out
}

/// A logged message as the file holds it: log time, publish time, payload.
#[derive(Debug, Clone, PartialEq)]
struct Logged {
    log_time: u64,
    publish_time: u64,
    data: Value,
}

/// Every message of the file through the mcap crate's reader, topic → messages in order.
fn read_back(path: &PathBuf) -> BTreeMap<String, Vec<Logged>> {
    let buf = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<Logged>> = BTreeMap::new();
    for msg in mcap::MessageStream::new(&buf).unwrap() {
        let msg = msg.unwrap();
        let Some(data) = decode(&msg) else {
            continue; // the 3-D scene
        };
        out.entry(msg.channel.topic.clone())
            .or_default()
            .push(Logged {
                log_time: msg.log_time,
                publish_time: msg.publish_time,
                data,
            });
    }
    // The crate's reader gives the same payloads.
    let topics = read_log(path).unwrap();
    assert_eq!(topics.len(), out.len());
    for (topic, msgs) in &out {
        let data: Vec<&Value> = msgs.iter().map(|m| &m.data).collect();
        assert_eq!(topics[topic].iter().collect::<Vec<_>>(), data, "{topic}");
    }
    out
}

/// The logged value at a field path `name` or `name[i]`.
fn field<'v>(msg: &'v Value, path: &str) -> Option<&'v Value> {
    match path.split_once('[') {
        Some((name, rest)) => {
            let i: usize = rest.trim_end_matches(']').parse().ok()?;
            msg.get(name)?.as_array()?.get(i)
        }
        None => msg.get(path),
    }
}

/// Why the logged value differs from the run, if it does.
fn mismatch(want: &Want, got: Option<&Value>) -> Option<String> {
    let num = |v: Option<f64>, got: Option<&Value>| -> Option<String> {
        let ok = match (v.filter(|v| v.is_finite()), got) {
            // A finite run value reads back bit for bit.
            (Some(v), Some(g)) => g.as_f64().is_some_and(|g| g.to_bits() == v.to_bits()),
            // NaN/∞ or None is written as null.
            (None, Some(g)) => g.is_null(),
            (_, None) => false,
        };
        (!ok).then(|| format!("run {v:?}, log {got:?}"))
    };
    match want {
        Want::Num(v) => num(Some(*v), got),
        Want::Opt(v) => num(*v, got),
        Want::Bool(b) => (got != Some(&Value::Bool(*b))).then(|| format!("run {b}, log {got:?}")),
        Want::Str(s) => {
            (got.and_then(Value::as_str) != Some(s)).then(|| format!("run {s:?}, log {got:?}"))
        }
    }
}

/// Compares the log with the run: every topic, every message, every field (and no field
/// more), the time stamps. Returns (topic, field) → samples compared, or the first
/// difference.
fn compare(
    want: &Expected,
    log: &BTreeMap<String, Vec<Logged>>,
) -> Result<BTreeMap<(String, String), usize>, String> {
    let topics: BTreeSet<&str> = TOPICS.iter().map(|(t, _, _)| *t).collect();
    let logged: BTreeSet<&str> = log.keys().map(String::as_str).collect();
    let wanted: BTreeSet<&str> = want.keys().copied().collect();
    if logged != wanted || !logged.is_subset(&topics) {
        return Err(format!(
            "topics: log {logged:?}, run {wanted:?}, known {topics:?}"
        ));
    }
    let mut counts = BTreeMap::new();
    for (topic, msgs) in want {
        let got = &log[*topic];
        if got.len() != msgs.len() {
            return Err(format!(
                "{topic}: {} messages, run {}",
                got.len(),
                msgs.len()
            ));
        }
        for (k, (w, g)) in msgs.iter().zip(got).enumerate() {
            let t = match w.first() {
                Some(("t", Want::Num(t))) => *t,
                _ => return Err(format!("{topic}[{k}]: no t")),
            };
            let ns = to_nanos(t).map_err(|e| e.to_string())?;
            if g.log_time != ns || g.publish_time != ns {
                return Err(format!(
                    "{topic}[{k}]: times {} / {} ns, run t = {t} s",
                    g.log_time, g.publish_time
                ));
            }
            // No field in the log that the comparison does not know.
            let keys: BTreeSet<String> = g
                .data
                .as_object()
                .map(|o| o.keys().cloned().collect())
                .unwrap_or_default();
            let names: BTreeSet<String> = w
                .iter()
                .map(|(n, _)| n.split('[').next().unwrap_or(n).to_string())
                .collect();
            if keys != names {
                return Err(format!("{topic}[{k}]: fields {keys:?}, compared {names:?}"));
            }
            for (name, wv) in w {
                if let Some(why) = mismatch(wv, field(&g.data, name)) {
                    return Err(format!("{topic}[{k}].{name} (t = {t}): {why}"));
                }
                *counts
                    .entry((topic.to_string(), name.to_string()))
                    .or_insert(0) += 1;
            }
            // Arrays have exactly the compared length.
            for (arr, n) in [("x", 5), ("p_diag", 5)] {
                if let Some(a) = g.data.get(arr) {
                    if a.as_array().map(Vec::len) != Some(n) {
                        return Err(format!("{topic}[{k}].{arr}: length"));
                    }
                }
            }
        }
    }
    Ok(counts)
}

/// A run written to a log and its replay; the replay checked against the trace.
struct LoggedRun {
    steps: Vec<Step>,
    log: BTreeMap<String, Vec<Logged>>,
    want: Expected,
}

fn logged_run(sc: &Scenario, seed: u64, name: &str) -> LoggedRun {
    let path = tmp(name);
    let res = simulate(sc, seed, Some(&path)).unwrap();
    let steps = replay(sc, seed);
    assert_replay_is_the_run(&res.trace, &steps);
    let log = read_back(&path);
    std::fs::remove_file(&path).unwrap();
    let want = expected(&steps);
    LoggedRun { steps, log, want }
}

/// The modes and phases a run goes through, by name, from the log.
fn seen(log: &BTreeMap<String, Vec<Logged>>) -> (BTreeSet<String>, BTreeSet<String>) {
    let names = |topic: &str, f: &str| -> BTreeSet<String> {
        log.get(topic)
            .map(|m| {
                m.iter()
                    .filter_map(|m| m.data[f].as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    (names("/mode", "mode"), names("/reference", "phase"))
}

/// Every mode change of the trace (the `mode` column changes) has its /mode message at the
/// same step, and no /mode message is written without a change.
fn mode_changes_match_the_trace(run: &LoggedRun) {
    let mut prev = None;
    let mut at = Vec::new();
    for s in &run.steps {
        if prev != Some(s.rec.mode) && prev.is_some() {
            at.push((s.t, s.rec.mode.as_str()));
        }
        prev = Some(s.rec.mode);
    }
    let logged: Vec<(f64, &str)> = run.log["/mode"]
        .iter()
        .map(|m| {
            (
                m.data["t"].as_f64().unwrap(),
                m.data["mode"].as_str().unwrap(),
            )
        })
        .collect();
    // The first step's change (from the initial mode) is not a change of the column.
    let logged_changes: Vec<(f64, &str)> = logged
        .iter()
        .copied()
        .filter(|(t, _)| *t > run.steps[0].t)
        .collect();
    assert_eq!(logged_changes, at, "/mode vs the trace's mode column");
}

fn assert_round_trip(run: &LoggedRun) -> BTreeMap<(String, String), usize> {
    let counts = compare(&run.want, &run.log).unwrap_or_else(|e| panic!("{e}"));
    mode_changes_match_the_trace(run);
    counts
}

/// Fields per topic, as the structs have them (arrays counted per element).
fn fields_compared(counts: &BTreeMap<(String, String), usize>) -> BTreeMap<String, usize> {
    let mut out = BTreeMap::new();
    for (topic, _) in counts.keys() {
        *out.entry(topic.clone()).or_insert(0) += 1;
    }
    out
}

/// Every phase name the generator/supervisor can report, from the core (`Phase::as_str`)
/// through the simulator's list `PHASES`; the match fails to compile if the core gains a
/// phase that `PHASES` does not list.
fn all_phase_names() -> BTreeSet<&'static str> {
    for p in PHASES {
        match p {
            Phase::Accelerate
            | Phase::Coast
            | Phase::Decelerate
            | Phase::Landed
            | Phase::Hold
            | Phase::Flare
            | Phase::Terminal => {}
        }
    }
    PHASES.iter().map(|p| p.as_str()).collect()
}

/// The default run (`quadland run`'s scenario): lands, with the flare.
#[test]
fn default_run_round_trips_every_field_of_every_topic() {
    let sc = Scenario::builtin(DEFAULT_SCENARIO).unwrap();
    let run = logged_run(&sc, sc.seed, "rt-default");
    let counts = assert_round_trip(&run);
    let n = run.steps.len();
    eprintln!(
        "default run: {n} steps, {} values compared",
        counts.values().sum::<usize>()
    );
    // Every topic, every field (arrays per element): /truth 6, /sensors 3, /estimate 22
    // (t, x 5, p_diag 5, nis, z, z_dot, zd, zd_dot, zd_ddot, rel, rel_dot, rel_sigma_dot,
    // rel_jerk_gain, rel_noise_scale), /reference 5, /control 6 per
    // step; /mode 3 per change.
    let per_topic = fields_compared(&counts);
    let want_fields: BTreeMap<String, usize> = [
        ("/control", 6),
        ("/estimate", 22),
        ("/mode", 3),
        ("/reference", 5),
        ("/sensors", 3),
        ("/truth", 6),
    ]
    .into_iter()
    .map(|(t, k)| (t.to_string(), k))
    .collect();
    assert_eq!(per_topic, want_fields);
    for ((topic, f), c) in &counts {
        if topic != "/mode" {
            assert_eq!(*c, n, "{topic}.{f}: one sample per step");
        }
    }
    let (modes, phases) = seen(&run.log);
    assert!(
        phases.contains("flare"),
        "the default landing flares: {phases:?}"
    );
    assert!(modes.contains("touchdown"), "{modes:?}");
    for p in &phases {
        assert!(all_phase_names().contains(p.as_str()), "{p}");
    }
    let mode_names: BTreeSet<&str> = MODES.iter().map(|m| m.as_str()).collect();
    for m in &modes {
        assert!(mode_names.contains(m.as_str()), "{m}");
    }
    // The schema's phase enum is exactly the core's phase names.
    let schema: Value = serde_json::from_str(ReferenceMsg::SCHEMA).unwrap();
    let allowed: BTreeSet<&str> = schema["properties"]["phase"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(allowed, all_phase_names());
}

/// The default scenario with bursts of 50 lost range samples (0.5 s at 100 Hz, as long as
/// the supervisor's measurement timeout) starting with probability 0.01 per sample. With
/// seed 3 the first landings are aborted when the range is lost, the vehicle climbs back,
/// and the third attempt lands (bursts of 100, half the range lost, kept the hover's
/// latency measurement from settling for 70 s): hover, landing, abort, touchdown, off on /mode and every
/// phase the supervisor uses (hold, the generator's phases, flare, landed). The seed only
/// picks a run that goes through these modes; the test asserts that it does, so a change
/// of the run that skips one fails here rather than testing less.
fn go_around_scenario() -> Scenario {
    Scenario::builtin(DEFAULT_SCENARIO)
        .unwrap()
        .with_overrides(&[
            (
                "sensors.distance.burst_prob".to_string(),
                toml::Value::Float(0.01),
            ),
            (
                "sensors.distance.burst_len".to_string(),
                toml::Value::Integer(50),
            ),
        ])
        .unwrap()
}

#[test]
fn go_around_run_round_trips_every_field_and_every_mode() {
    let sc = go_around_scenario();
    let run = logged_run(&sc, 3, "rt-go-around");
    let counts = assert_round_trip(&run);
    assert_eq!(fields_compared(&counts).values().sum::<usize>(), 45);
    eprintln!(
        "go-around run: {} steps, {} mode changes, {} values compared",
        run.steps.len(),
        run.log["/mode"].len(),
        counts.values().sum::<usize>()
    );
    let (modes, phases) = seen(&run.log);
    let aborts = run.log["/mode"]
        .iter()
        .filter(|m| m.data["mode"] == "abort")
        .count();
    assert!(aborts >= 1, "a go-around: {modes:?}");
    let mode_names: BTreeSet<String> = MODES.iter().map(|m| m.as_str().to_string()).collect();
    // Every mode the simulator knows occurs (the initial hover as the first step's mode).
    let mut all_modes = modes.clone();
    all_modes.insert(run.steps[0].rec.mode.as_str().to_string());
    assert_eq!(all_modes, mode_names, "modes seen");
    // With the flare (the default) the generator's `landed` is replaced by `flare`; a run
    // without it (`flare_height = 0`, the paper's generator straight to the deck) goes
    // through `landed`. The three runs together see every phase name the core has.
    let plain = Scenario::builtin(DEFAULT_SCENARIO)
        .unwrap()
        .with_overrides(&[("lander.flare_height".to_string(), toml::Value::Float(0.0))])
        .unwrap();
    let no_flare = logged_run(&plain, plain.seed, "rt-no-flare");
    let n = assert_round_trip(&no_flare).values().sum::<usize>();
    eprintln!(
        "no-flare run: {} steps, {n} values compared",
        no_flare.steps.len()
    );
    let (_, phases_no_flare) = seen(&no_flare.log);
    assert!(
        phases.contains("flare") && !phases.contains("landed"),
        "{phases:?}"
    );
    assert!(phases_no_flare.contains("landed"), "{phases_no_flare:?}");
    // The terminal descent (`terminal_decel` > 0, the sea scenarios' setting) ends the
    // landing in `terminal`, then `flare`.
    let with_terminal = Scenario::builtin(DEFAULT_SCENARIO)
        .unwrap()
        .with_overrides(&[("lander.terminal_decel".to_string(), toml::Value::Float(4.4))])
        .unwrap();
    let terminal = logged_run(&with_terminal, with_terminal.seed, "rt-terminal");
    assert_round_trip(&terminal);
    let (_, phases_terminal) = seen(&terminal.log);
    assert!(
        phases_terminal.contains("terminal") && phases_terminal.contains("flare"),
        "{phases_terminal:?}"
    );
    let union: BTreeSet<&str> = phases
        .iter()
        .chain(&phases_no_flare)
        .chain(&phases_terminal)
        .map(String::as_str)
        .collect();
    assert_eq!(union, all_phase_names(), "phases seen");
}

/// The comparison can fail: one field of one message changed in memory (by the smallest
/// step an f64 can take, or a flipped bool, or another name) is reported, for a sample of
/// every topic and field.
#[test]
fn a_corrupted_field_fails_the_comparison() {
    let sc = go_around_scenario();
    let run = logged_run(&sc, 2, "rt-corrupt");
    assert!(compare(&run.want, &run.log).is_ok());
    let mut tried = 0;
    for (topic, msgs) in &run.log {
        let keys: Vec<String> = msgs[0].data.as_object().unwrap().keys().cloned().collect();
        for key in keys {
            // The last message of the topic (another index than the first).
            let k = msgs.len() - 1;
            let mut log = run.log.clone();
            let v = &mut log.get_mut(topic).unwrap()[k].data[&key];
            *v = match v.take() {
                Value::Number(n) => {
                    let f = n.as_f64().unwrap();
                    Value::from(f64::from_bits(f.to_bits() + 1))
                }
                Value::Null => Value::from(0.0),
                Value::Bool(b) => Value::Bool(!b),
                Value::String(s) => Value::String(format!("{s}x")),
                Value::Array(mut a) => {
                    let f = a[2].as_f64().unwrap();
                    a[2] = Value::from(f64::from_bits(f.to_bits() ^ 1));
                    Value::Array(a)
                }
                Value::Object(_) => unreachable!("flat messages"),
            };
            let err = compare(&run.want, &log).expect_err(&format!("{topic}.{key} corrupted"));
            assert!(err.contains(topic.as_str()), "{err}");
            tried += 1;
        }
        // A missing message and a shifted time stamp are caught as well.
        let mut log = run.log.clone();
        log.get_mut(topic).unwrap().pop();
        assert!(
            compare(&run.want, &log).is_err(),
            "{topic}: message dropped"
        );
        let mut log = run.log.clone();
        log.get_mut(topic).unwrap()[0].log_time += 1;
        assert!(compare(&run.want, &log).is_err(), "{topic}: time stamp");
    }
    assert_eq!(
        tried,
        3 + 14 + 6 + 5 + 3 + 6,
        "every field of every topic corrupted once"
    );
    // A NaN of the run must read back as null, not as a number: an expected NaN against a
    // logged 0 fails.
    assert!(mismatch(&Want::Num(f64::NAN), Some(&Value::from(0.0))).is_some());
    assert!(mismatch(&Want::Num(f64::NAN), Some(&Value::Null)).is_none());
    assert!(mismatch(&Want::Opt(None), Some(&Value::from(0.0))).is_some());
    assert!(mismatch(&Want::Num(0.0), Some(&Value::Null)).is_some());
    assert!(mismatch(&Want::Num(0.0), Some(&Value::from(-0.0))).is_some());
}

/// The precision claim behind the bit-for-bit comparisons: any finite f64 written in a
/// message reads back with the same bits, through the file and `read_log`. Hard cases
/// (signed zero, subnormals, extremes, 17-digit values) and 20 000 bit patterns from a
/// fixed-seed generator (splitmix64), non-finite ones skipped.
#[test]
fn any_finite_f64_round_trips_bit_for_bit() {
    let mut values = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        f64::from_bits(1),
        -f64::from_bits(0x000f_ffff_ffff_ffff),
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        0.1 + 0.2,
        1.0 / 3.0,
        9_007_199_254_740_993.0,
        2.225_073_858_507_201e-308,
    ];
    let mut state = 0x5eed_u64;
    while values.len() < 20_000 {
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        let v = f64::from_bits(z ^ (z >> 31));
        if v.is_finite() {
            values.push(v);
        }
    }
    let path = tmp("f64-bits");
    let mut log = Logger::create(&path, &LogMeta::new("bits", 0)).unwrap();
    for (k, v) in values.iter().enumerate() {
        log.write(&SensorsMsg {
            t: k as f64 * 1e-3,
            rel_distance: Some(*v),
            accel: -*v,
        })
        .unwrap();
    }
    log.finish().unwrap();
    let topics = read_log(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    let back = &topics["/sensors"];
    assert_eq!(back.len(), values.len());
    for (v, m) in values.iter().zip(back) {
        let r = m["rel_distance"].as_f64().unwrap();
        let a = m["accel"].as_f64().unwrap();
        assert_eq!(r.to_bits(), v.to_bits(), "{v:e} read back as {r:e}");
        assert_eq!(a.to_bits(), (-*v).to_bits(), "{:e} read back as {a:e}", -*v);
    }
}

/// `docs/foxglove-layout.json` plots and lists only what a log holds: every `paths[].value`
/// (`/topic.field`) and `topicPath` names a quadland topic and one of its fields, and its
/// 3-D panel shows `/scene` in the `world` frame.
#[test]
fn the_foxglove_layout_names_only_logged_topics_and_fields() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/foxglove-layout.json");
    let layout: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let fields: BTreeMap<&str, Vec<&str>> = [
        (TruthMsg::TOPIC, TruthMsg::FIELDS),
        (SensorsMsg::TOPIC, SensorsMsg::FIELDS),
        (EstimateMsg::TOPIC, EstimateMsg::FIELDS),
        (ReferenceMsg::TOPIC, ReferenceMsg::FIELDS),
        (ControlMsg::TOPIC, ControlMsg::FIELDS),
        (ModeMsg::TOPIC, ModeMsg::FIELDS),
    ]
    .into_iter()
    .map(|(t, f)| (t, f.iter().map(|f| f.name).collect()))
    .collect();
    let panels = layout["configById"].as_object().unwrap();
    let mut checked = 0;
    for (id, config) in panels {
        for p in config["paths"].as_array().into_iter().flatten() {
            let value = p["value"].as_str().unwrap();
            let (topic, field) = value.split_once('.').unwrap();
            assert!(
                fields.get(topic).is_some_and(|f| f.contains(&field)),
                "{id}: {value} is not a logged topic and field"
            );
            checked += 1;
        }
        if let Some(topic) = config["topicPath"].as_str() {
            assert!(fields.contains_key(topic), "{id}: {topic}");
        }
    }
    assert!(checked >= 8, "the layout plots {checked} series");
    let three_d = &panels["3D!quadland"];
    assert_eq!(three_d["followTf"], "world");
    assert_eq!(three_d["topics"]["/scene"]["visible"], true);
}
