//! `quadland run --live`: a viewer on localhost, speaking the Foxglove WebSocket protocol
//! (`foxglove.sdk.v1`) with a plain WebSocket client, is advertised every topic of the log,
//! subscribes to all, and receives messages on every one of them during a landing.

use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::Duration;
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, connect};

/// The topics of a protobuf log (src/log.rs): the six quadland topics and the 3-D scene.
const TOPICS: [&str; 8] = [
    "/truth",
    "/sensors",
    "/estimate",
    "/reference",
    "/control",
    "/mode",
    "/scene",
    "/tf",
];

#[test]
fn a_live_run_reaches_a_local_viewer_with_every_topic() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("live.mcap");
    // fig6-oscillating lands (so /mode changes); at 40× it takes about a second of wall
    // time once the viewer has subscribed (--live-wait).
    let mut child = Command::new(env!("CARGO_BIN_EXE_quadland"))
        .args(["run", "fig6-oscillating", "--live", "--live-port", "0"])
        .args(["--live-wait", "--speed", "40", "--log"])
        .arg(&log)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let url = loop {
        let line = lines
            .next()
            .expect("the run prints the live address")
            .unwrap();
        if let Some(rest) = line.strip_prefix("live:") {
            break rest.split_whitespace().next().unwrap().to_string();
        }
    };
    assert!(url.starts_with("ws://127.0.0.1:"), "{url}");
    // The rest of the output, so that the child never blocks on a full pipe.
    let drain = std::thread::spawn(move || lines.map_while(Result::ok).collect::<Vec<_>>());

    let mut request = url.as_str().into_client_request().unwrap();
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        HeaderValue::from_static("foxglove.sdk.v1"),
    );
    let (mut ws, response) = connect(request).unwrap();
    assert_eq!(
        response.headers()["Sec-WebSocket-Protocol"],
        "foxglove.sdk.v1"
    );
    if let MaybeTlsStream::Plain(s) = ws.get_ref() {
        s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    }

    // serverInfo, then the advertisements: channel id → topic, with their schemas.
    let mut channels: BTreeMap<u64, String> = BTreeMap::new();
    while channels.len() < TOPICS.len() {
        let Message::Text(text) = ws.read().unwrap() else {
            continue;
        };
        let msg: Value = serde_json::from_str(&text).unwrap();
        if msg["op"] == "advertise" {
            for ch in msg["channels"].as_array().unwrap() {
                let topic = ch["topic"].as_str().unwrap().to_string();
                let want = if topic == "/scene" || topic == "/tf" {
                    "foxglove."
                } else {
                    "quadland."
                };
                assert!(ch["schemaName"].as_str().unwrap().starts_with(want), "{ch}");
                assert_eq!(ch["encoding"], "protobuf");
                channels.insert(ch["id"].as_u64().unwrap(), topic);
            }
        }
    }
    let mut advertised: Vec<&str> = channels.values().map(String::as_str).collect();
    advertised.sort_unstable();
    let mut want = TOPICS.to_vec();
    want.sort_unstable();
    assert_eq!(advertised, want);

    // Subscribe to every channel (subscription id i + 1 for the i-th).
    let subs: Vec<Value> = channels
        .keys()
        .enumerate()
        .map(|(i, id)| json!({ "id": i + 1, "channelId": id }))
        .collect();
    let by_sub: BTreeMap<u32, String> = channels
        .values()
        .enumerate()
        .map(|(i, t)| (i as u32 + 1, t.clone()))
        .collect();
    ws.send(Message::Text(
        json!({ "op": "subscribe", "subscriptions": subs })
            .to_string()
            .into(),
    ))
    .unwrap();

    // Message data: opcode 1, subscription id (u32 LE), time (u64 LE), the payload.
    let mut received: BTreeMap<String, usize> = BTreeMap::new();
    loop {
        match ws.read() {
            Ok(Message::Binary(b)) if b.first() == Some(&1) && b.len() >= 13 => {
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let topic = by_sub.get(&sub).expect("a subscription of ours").clone();
                *received.entry(topic).or_default() += 1;
            }
            Ok(Message::Close(_)) | Err(_) => break,
            Ok(_) => {}
        }
    }
    let status = child.wait().unwrap();
    let out = drain.join().unwrap().join("\n");
    assert!(status.success(), "the run failed: {status}\n{out}");
    for topic in TOPICS {
        assert!(
            received.get(topic).copied().unwrap_or(0) > 0,
            "no message on {topic}: {received:?}"
        );
    }
    // Every control step reaches the viewer: as many /truth messages as the file has.
    let file = quadland_sim::log::read_log(&log).unwrap();
    assert_eq!(received["/truth"], file["/truth"].len());
}
