//! MCAP logs of a run. By default every message is protobuf (`message_encoding =
//! "protobuf"`, a `FileDescriptorSet` per schema, see [`crate::log_proto`]); with
//! [`LogFormat::Json`] it is JSON with a JSON Schema per topic (`"json"` / `"jsonschema"`).
//! Foxglove and the `mcap` tools read both.
//!
//! | topic        | message          | schema |
//! |--------------|------------------|--------|
//! | `/truth`     | [`TruthMsg`]     | `quadland.Truth` |
//! | `/sensors`   | [`SensorsMsg`]   | `quadland.Sensors` |
//! | `/estimate`  | [`EstimateMsg`]  | `quadland.Estimate` |
//! | `/reference` | [`ReferenceMsg`] | `quadland.Reference` |
//! | `/control`   | [`ControlMsg`]   | `quadland.Control` |
//! | `/mode`      | [`ModeMsg`]      | `quadland.Mode` |
//! | `/tf`        | the frames `deck`, `vehicle`, `reference` in `world` | `foxglove.FrameTransforms` |
//! | `/scene`     | the deck, the vehicle and the reference as 3-D entities | `foxglove.SceneUpdate` |
//!
//! `/tf` and `/scene` (protobuf logs only) use Foxglove's own schemas, so that a log
//! opened in Foxglove's 3-D panel shows the landing (see [`crate::log_scene`] and the
//! layout `docs/foxglove-layout.json`); [`read_log`] returns the six `quadland` topics.
//!
//! Log and publish times are the sim time in nanoseconds. The file also holds a metadata
//! record `"quadland"` (scenario name, seed, crate version) and, when given, the scenario
//! file as the attachment `scenario.toml`.
//!
//! Floats are written in shortest round-trip form (and read back bit-exact); a NaN or an
//! infinity is written as JSON `null`, as serde_json does, and so is an `Option`'s `None`.
//! `tests/log.rs` reads a simulated run's log back and compares every field of every topic
//! with the run, bit for bit.
//!
//! **Interrupted runs.** Messages go into zstd-compressed chunks of at most
//! [`LogOptions::chunk_size`] bytes (64 KiB by default); every closed chunk is complete on
//! disk. Call [`Logger::finish`] on every exit path, including a Ctrl-C handler (set a flag
//! in the handler, leave the loop, call `finish`); [`Logger::flush`] closes the current
//! chunk so that everything so far survives a crash; if the logger is dropped without
//! `finish` (a panic unwinding), the mcap writer still finishes the file but the error is
//! lost. A file cut short (no summary) can still be read with [`recover_log`].
//!
//! ```
//! use quadland_sim::log::{read_log, Logger, LogMeta, TruthMsg};
//! let path = std::env::temp_dir().join(format!("quadland-doc-{}.mcap", std::process::id()));
//! let mut log = Logger::create(&path, &LogMeta::new("doc", 7)).unwrap();
//! log.write(&TruthMsg { t: 0.0, z: 3.0, z_dot: 0.0, zd: 0.0, zd_dot: 0.6, contact: false }).unwrap();
//! log.finish().unwrap();
//! let topics = read_log(&path).unwrap();
//! assert_eq!(topics["/truth"][0]["z"], 3.0);
//! std::fs::remove_file(&path).unwrap();
//! ```

use crate::error::{Result, SimError};
use crate::log_live::{Live, LiveOptions};
use crate::log_proto::{self, Field, ProtoMessage, proto_message};
use crate::log_scene;
use crate::log_writer::{BATCH_BYTES, Batch, Entry, Registration, Sink, WriterThread};
use mcap::records::Metadata;
use mcap::{Attachment, Compression, WriteOptions};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A message type with its topic, its JSON Schema and its protobuf encoding.
pub trait LogMessage: Serialize + ProtoMessage {
    /// Topic name, e.g. `"/truth"`.
    const TOPIC: &'static str;
    /// Schema name, e.g. `"quadland.Truth"`.
    const SCHEMA_NAME: &'static str;
    /// The JSON Schema (draft 2020-12) of the message, as text.
    const SCHEMA: &'static str;
    /// Sim time of the message, s (≥ 0).
    fn time(&self) -> f64;
    /// The frames of the 3-D scene this message moves (none by default).
    fn moves(&self) -> log_scene::Moves {
        log_scene::Moves::default()
    }
}

macro_rules! log_message {
    ($ty:ident, $topic:literal, $name:literal, $schema:expr) => {
        log_message!($ty, $topic, $name, $schema, |_m| log_scene::Moves::default(
        ));
    };
    ($ty:ident, $topic:literal, $name:literal, $schema:expr, |$m:ident| $moves:expr) => {
        impl LogMessage for $ty {
            const TOPIC: &'static str = $topic;
            const SCHEMA_NAME: &'static str = $name;
            const SCHEMA: &'static str = $schema;
            fn time(&self) -> f64 {
                self.t
            }
            fn moves(&self) -> log_scene::Moves {
                let $m = self;
                $moves
            }
        }
    };
}

/// `/truth`: the true vehicle and platform state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthMsg {
    /// Sim time, s.
    pub t: f64,
    /// Height z, m.
    pub z: f64,
    /// Velocity ż, m/s.
    pub z_dot: f64,
    /// Platform height z_d, m.
    pub zd: f64,
    /// Platform velocity ż_d, m/s.
    pub zd_dot: f64,
    /// Resting on the platform.
    pub contact: bool,
}

/// `/sensors`: what the estimator received.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorsMsg {
    /// Sim time, s.
    pub t: f64,
    /// Relative distance y = z − z_d, m; `null` when no sample arrived.
    pub rel_distance: Option<f64>,
    /// Vertical acceleration, m/s².
    pub accel: f64,
}

/// `/estimate`: the UKF output (§V).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EstimateMsg {
    /// Sim time, s.
    pub t: f64,
    /// State x = (z, ż, s, c, ω) of eq. (18) (the first five UKF states); the simulator
    /// writes 0 for an entry that is not finite and all zeros before the UKF runs.
    pub x: [f64; 5],
    /// Diagonal of the covariance P (same five states, same zeros).
    pub p_diag: [f64; 5],
    /// Normalised innovation squared of the last distance update; `null` without one.
    pub nis: Option<f64>,
    /// ẑ, m.
    pub z: f64,
    /// ż̂, m/s.
    pub z_dot: f64,
    /// ẑ_d, m.
    pub zd: f64,
    /// ż̂_d, m/s.
    pub zd_dot: f64,
    /// z̈̂_d, m/s².
    pub zd_ddot: f64,
    /// The relative-state observer's ŷ, m (`null` before its first sample).
    pub rel: Option<f64>,
    /// The relative-state observer's ẏ̂, m/s (`null` before its first sample).
    pub rel_dot: Option<f64>,
    /// The relative-state observer's σ(ẏ), m/s (`null` before its first sample).
    #[serde(default)]
    pub rel_sigma_dot: Option<f64>,
    /// The relative-state observer's whiteness gain k on q_j² (`null` before its first
    /// sample).
    #[serde(default)]
    pub rel_jerk_gain: Option<f64>,
    /// The relative-state observer's measured range-noise scale λ of its covariance
    /// (`null` before its first sample).
    #[serde(default)]
    pub rel_noise_scale: Option<f64>,
}

/// `/reference`: the landing reference (§IV).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReferenceMsg {
    /// Sim time, s.
    pub t: f64,
    /// z_r, m.
    pub z: f64,
    /// ż_r, m/s.
    pub z_dot: f64,
    /// z̈_r, m/s².
    pub z_ddot: f64,
    /// Phase name, the core's `Phase::as_str` (`accelerate`, `coast`, `decelerate`,
    /// `landed`, `hold`, `flare`, `terminal`; the schema's enum lists the same names, a test checks it
    /// against the core's phases).
    pub phase: String,
}

/// `/control`: the ARC output (§III).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControlMsg {
    /// Sim time, s.
    pub t: f64,
    /// Thrust command u, N.
    pub u: f64,
    /// Parameter estimate θ̂, kg (0 on a step without ARC output, e.g. a baseline).
    pub theta_hat: f64,
    /// Filtered tracking error w1 (0 without ARC output).
    pub w1: f64,
    /// Filtered tracking error w2 (0 without ARC output).
    pub w2: f64,
    /// The command hit a thrust limit (false without ARC output).
    pub saturated: bool,
}

/// `/mode`: a supervisor mode change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeMsg {
    /// Sim time, s.
    pub t: f64,
    /// The new mode.
    pub mode: String,
    /// Why it changed.
    pub reason: String,
}

const TRUTH_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Truth","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"z":{"type":"number","description":"height, m"},"z_dot":{"type":"number","description":"velocity, m/s"},"zd":{"type":"number","description":"platform height, m"},"zd_dot":{"type":"number","description":"platform velocity, m/s"},"contact":{"type":"boolean","description":"resting on the platform"}},"required":["t","z","z_dot","zd","zd_dot","contact"]}"#;
const SENSORS_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Sensors","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"rel_distance":{"type":["number","null"],"description":"relative distance z - zd, m; null when no sample"},"accel":{"type":"number","description":"vertical acceleration, m/s^2"}},"required":["t","rel_distance","accel"]}"#;
const ESTIMATE_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Estimate","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"x":{"type":"array","items":{"type":"number"},"minItems":5,"maxItems":5,"description":"state (z, z_dot, s, c, omega)"},"p_diag":{"type":"array","items":{"type":"number"},"minItems":5,"maxItems":5,"description":"covariance diagonal"},"nis":{"type":["number","null"],"description":"normalised innovation squared"},"z":{"type":"number","description":"m"},"z_dot":{"type":"number","description":"m/s"},"zd":{"type":"number","description":"m"},"zd_dot":{"type":"number","description":"m/s"},"zd_ddot":{"type":"number","description":"m/s^2"},"rel":{"type":["number","null"],"description":"relative-state observer y, m"},"rel_dot":{"type":["number","null"],"description":"relative-state observer y rate, m/s"},"rel_sigma_dot":{"type":["number","null"],"description":"relative-state observer sigma of the y rate, m/s"},"rel_jerk_gain":{"type":["number","null"],"description":"relative-state observer whiteness gain on the deck-jerk density squared"},"rel_noise_scale":{"type":["number","null"],"description":"relative-state observer measured range-noise scale of its covariance"}},"required":["t","x","p_diag","nis","z","z_dot","zd","zd_dot","zd_ddot","rel","rel_dot","rel_sigma_dot","rel_jerk_gain","rel_noise_scale"]}"#;
const REFERENCE_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Reference","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"z":{"type":"number","description":"z_r, m"},"z_dot":{"type":"number","description":"m/s"},"z_ddot":{"type":"number","description":"m/s^2"},"phase":{"type":"string","enum":["accelerate","coast","decelerate","landed","hold","flare","terminal"]}},"required":["t","z","z_dot","z_ddot","phase"]}"#;
const CONTROL_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Control","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"u":{"type":"number","description":"thrust command, N"},"theta_hat":{"type":"number","description":"parameter estimate, kg"},"w1":{"type":"number"},"w2":{"type":"number"},"saturated":{"type":"boolean"}},"required":["t","u","theta_hat","w1","w2","saturated"]}"#;
const MODE_SCHEMA: &str = r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"quadland.Mode","type":"object","properties":{"t":{"type":"number","description":"sim time, s"},"mode":{"type":"string"},"reason":{"type":"string"}},"required":["t","mode","reason"]}"#;

log_message!(TruthMsg, "/truth", "quadland.Truth", TRUTH_SCHEMA, |m| {
    log_scene::Moves {
        deck: Some(m.zd),
        vehicle: Some(m.z),
        reference: None,
    }
});
log_message!(SensorsMsg, "/sensors", "quadland.Sensors", SENSORS_SCHEMA);
log_message!(
    EstimateMsg,
    "/estimate",
    "quadland.Estimate",
    ESTIMATE_SCHEMA
);
log_message!(
    ReferenceMsg,
    "/reference",
    "quadland.Reference",
    REFERENCE_SCHEMA,
    |m| log_scene::Moves {
        deck: None,
        vehicle: None,
        reference: Some(m.z),
    }
);
log_message!(ControlMsg, "/control", "quadland.Control", CONTROL_SCHEMA);
log_message!(ModeMsg, "/mode", "quadland.Mode", MODE_SCHEMA);

proto_message!(TruthMsg, "Truth", { 1 t: Double, 2 z: Double, 3 z_dot: Double, 4 zd: Double, 5 zd_dot: Double, 6 contact: Bool });
proto_message!(SensorsMsg, "Sensors", { 1 t: Double, 2 rel_distance: OptDouble, 3 accel: Double });
proto_message!(EstimateMsg, "Estimate", {
    1 t: Double, 2 x: Doubles, 3 p_diag: Doubles, 4 nis: OptDouble, 5 z: Double, 6 z_dot: Double,
    7 zd: Double, 8 zd_dot: Double, 9 zd_ddot: Double, 10 rel: OptDouble, 11 rel_dot: OptDouble,
    12 rel_sigma_dot: OptDouble, 13 rel_jerk_gain: OptDouble, 14 rel_noise_scale: OptDouble,
});
proto_message!(ReferenceMsg, "Reference", { 1 t: Double, 2 z: Double, 3 z_dot: Double, 4 z_ddot: Double, 5 phase: Str });
proto_message!(ControlMsg, "Control", { 1 t: Double, 2 u: Double, 3 theta_hat: Double, 4 w1: Double, 5 w2: Double, 6 saturated: Bool });
proto_message!(ModeMsg, "Mode", { 1 t: Double, 2 mode: Str, 3 reason: Str });

/// The fields of the `quadland` schema named `name` (`"quadland.Truth"`, …).
pub fn proto_fields(name: &str) -> Option<&'static [Field]> {
    Some(match name {
        "quadland.Truth" => TruthMsg::FIELDS,
        "quadland.Sensors" => SensorsMsg::FIELDS,
        "quadland.Estimate" => EstimateMsg::FIELDS,
        "quadland.Reference" => ReferenceMsg::FIELDS,
        "quadland.Control" => ControlMsg::FIELDS,
        "quadland.Mode" => ModeMsg::FIELDS,
        _ => return None,
    })
}

/// (topic, schema name, schema) of every topic this crate writes, in registration order.
pub const TOPICS: [(&str, &str, &str); 6] = [
    (TruthMsg::TOPIC, TruthMsg::SCHEMA_NAME, TruthMsg::SCHEMA),
    (
        SensorsMsg::TOPIC,
        SensorsMsg::SCHEMA_NAME,
        SensorsMsg::SCHEMA,
    ),
    (
        EstimateMsg::TOPIC,
        EstimateMsg::SCHEMA_NAME,
        EstimateMsg::SCHEMA,
    ),
    (
        ReferenceMsg::TOPIC,
        ReferenceMsg::SCHEMA_NAME,
        ReferenceMsg::SCHEMA,
    ),
    (
        ControlMsg::TOPIC,
        ControlMsg::SCHEMA_NAME,
        ControlMsg::SCHEMA,
    ),
    (ModeMsg::TOPIC, ModeMsg::SCHEMA_NAME, ModeMsg::SCHEMA),
];

/// Name of the metadata record.
pub const METADATA_NAME: &str = "quadland";
/// Name of the scenario attachment.
pub const SCENARIO_ATTACHMENT: &str = "scenario.toml";

/// What the log says about its run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogMeta {
    /// Scenario name.
    pub scenario: String,
    /// Run seed.
    pub seed: u64,
    /// The scenario file's text (TOML), stored as the attachment `scenario.toml`.
    pub scenario_toml: Option<String>,
    /// More metadata entries (added to the `"quadland"` record).
    pub extra: BTreeMap<String, String>,
}

impl LogMeta {
    /// Metadata for `scenario` run with `seed`, without an attachment.
    pub fn new(scenario: impl Into<String>, seed: u64) -> Self {
        Self {
            scenario: scenario.into(),
            seed,
            ..Self::default()
        }
    }
}

/// The encoding of the messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogFormat {
    /// Protobuf (the default): compact and fast; Foxglove's 3-D scene topics included.
    #[default]
    Protobuf,
    /// JSON with JSON Schemas: readable with any JSON tool; no 3-D scene topics.
    Json,
}

impl std::str::FromStr for LogCompression {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "zstd" => Ok(Self::Zstd),
            "lz4" => Ok(Self::Lz4),
            "none" => Ok(Self::None),
            _ => Err(SimError::Log(format!(
                "log compression {s:?}: expected \"lz4\", \"zstd\" or \"none\""
            ))),
        }
    }
}

impl std::str::FromStr for LogFormat {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "protobuf" => Ok(Self::Protobuf),
            "json" => Ok(Self::Json),
            _ => Err(SimError::Log(format!(
                "log format {s:?}: expected \"protobuf\" or \"json\""
            ))),
        }
    }
}

/// The chunk compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogCompression {
    /// zstd (smaller files, slower).
    Zstd,
    /// LZ4 (the default: several times faster to write than zstd, larger files).
    #[default]
    Lz4,
    /// None.
    None,
}

/// Writer settings.
#[derive(Debug, Clone, Copy)]
pub struct LogOptions {
    /// Also serve the run live over the Foxglove WebSocket protocol (default `None`).
    pub live: Option<LiveOptions>,
    /// The message encoding (default [`LogFormat::Protobuf`]).
    pub format: LogFormat,
    /// The chunk compression (default [`LogCompression::Lz4`]).
    pub compression: LogCompression,
    /// Target uncompressed chunk size, bytes (default 64 KiB: a few seconds of a 50 Hz
    /// run, the most an interrupted run can lose when not finished).
    pub chunk_size: u64,
    /// zstd level (default 0: zstd's default, 3).
    pub compression_level: u32,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            live: None,
            format: LogFormat::Protobuf,
            compression: LogCompression::Lz4,
            chunk_size: 64 * 1024,
            compression_level: 0,
        }
    }
}

/// What [`Logger::finish`] reports.
#[derive(Debug, Clone, PartialEq)]
pub struct LogSummary {
    /// The file written.
    pub path: PathBuf,
    /// Messages written.
    pub messages: u64,
    /// Chunks written.
    pub chunks: usize,
}

/// An MCAP log of one run. Schemas and channels are registered once, at creation for the
/// topics of this module (and at first use for any other [`LogMessage`]). Messages are
/// encoded on the caller's thread and written by a writer thread
/// ([`crate::log_writer`]); a write error is reported by [`Logger::flush`] or
/// [`Logger::finish`].
pub struct Logger {
    /// `None` once finished.
    thread: Option<WriterThread>,
    /// The topics, in registration order (a message's channel is its index here).
    topics: Vec<&'static str>,
    path: PathBuf,
    messages: u64,
    format: LogFormat,
    /// The batch being filled.
    batch: Batch,
    /// The 3-D scene's frames (protobuf logs): the newest deck, vehicle and reference
    /// heights.
    scene: Option<log_scene::Frames>,
    /// The live view, when served.
    live: Option<Live>,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("path", &self.path)
            .field("messages", &self.messages)
            .finish_non_exhaustive()
    }
}

/// Sim time in s → MCAP time stamp in ns.
pub fn to_nanos(t: f64) -> Result<u64> {
    if (0.0..1.8e10).contains(&t) {
        Ok((t * 1e9).round() as u64)
    } else {
        Err(SimError::Log(format!(
            "time stamp {t} s is not finite, >= 0 and < 1.8e10 s"
        )))
    }
}

impl Logger {
    /// Creates (truncates) `path` with the default [`LogOptions`].
    pub fn create(path: impl AsRef<Path>, meta: &LogMeta) -> Result<Self> {
        Self::create_with_options(path, meta, &LogOptions::default())
    }

    /// Creates (truncates) `path`, registers the schemas and channels, and writes the
    /// metadata record and the scenario attachment.
    pub fn create_with_options(
        path: impl AsRef<Path>,
        meta: &LogMeta,
        options: &LogOptions,
    ) -> Result<Self> {
        if let Some(live) = &options.live {
            live.validate()?;
        }
        let path = path.as_ref().to_path_buf();
        let file = BufWriter::new(File::create(&path)?);
        let mut writer = WriteOptions::new()
            .profile("")
            .compression(match options.compression {
                LogCompression::Zstd => Some(Compression::Zstd),
                LogCompression::Lz4 => Some(Compression::Lz4),
                LogCompression::None => None,
            })
            .compression_level(options.compression_level)
            // Single-threaded zstd: sweeps run many loggers in parallel already.
            .compression_threads(0)
            .chunk_size(Some(options.chunk_size))
            .create(file)?;
        let mut entries = BTreeMap::new();
        entries.insert("scenario".to_string(), meta.scenario.clone());
        entries.insert("seed".to_string(), meta.seed.to_string());
        entries.insert("version".to_string(), env!("CARGO_PKG_VERSION").to_string());
        for (k, v) in &meta.extra {
            entries.insert(k.clone(), v.clone());
        }
        writer.write_metadata(&Metadata {
            name: METADATA_NAME.to_string(),
            metadata: entries,
        })?;
        if let Some(toml) = &meta.scenario_toml {
            writer.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name: SCENARIO_ATTACHMENT.to_string(),
                media_type: "application/toml".to_string(),
                data: Cow::Borrowed(toml.as_bytes()),
            })?;
        }
        let mut sink = Sink::new(writer);
        let mut topics = Vec::with_capacity(8);
        let mut registrations = Vec::with_capacity(8);
        let mut add = |topic: &'static str, r: Registration| -> Result<()> {
            sink.register(&r)?;
            topics.push(topic);
            registrations.push(r);
            Ok(())
        };
        add(TruthMsg::TOPIC, registration::<TruthMsg>(options.format))?;
        add(
            SensorsMsg::TOPIC,
            registration::<SensorsMsg>(options.format),
        )?;
        add(
            EstimateMsg::TOPIC,
            registration::<EstimateMsg>(options.format),
        )?;
        add(
            ReferenceMsg::TOPIC,
            registration::<ReferenceMsg>(options.format),
        )?;
        add(
            ControlMsg::TOPIC,
            registration::<ControlMsg>(options.format),
        )?;
        add(ModeMsg::TOPIC, registration::<ModeMsg>(options.format))?;
        let scene = options.format == LogFormat::Protobuf;
        if scene {
            for (topic, schema) in log_scene::schemas() {
                add(
                    topic,
                    Registration {
                        topic: topic.to_string(),
                        schema_name: schema.name,
                        schema_encoding: schema.encoding,
                        schema: schema.data,
                        message_encoding: "protobuf".to_string(),
                    },
                )?;
            }
        }
        let live = match options.live {
            Some(o) => Some(Live::start(o, &registrations)?),
            None => None,
        };
        let mut logger = Self {
            live,
            thread: Some(WriterThread::spawn(sink)?),
            topics,
            path,
            messages: 0,
            format: options.format,
            batch: Batch::with_capacity(),
            scene: scene.then(log_scene::Frames::default),
        };
        if scene {
            let update = log_scene::scene_update();
            if let Some(live) = logger.live.as_mut() {
                let slot = logger
                    .topics
                    .iter()
                    .position(|t| *t == log_scene::SCENE_TOPIC);
                if let Some(slot) = slot {
                    live.keep_scene(slot, &update);
                }
            }
            logger.push(log_scene::SCENE_TOPIC, 0, |buf| {
                buf.extend_from_slice(&update);
                Ok(())
            })?;
        }
        Ok(logger)
    }

    /// The channel slot of `topic`, registering `M` on first use.
    fn slot_of<M: LogMessage>(&mut self) -> Result<u16> {
        let slot = match self.topics.iter().position(|t| *t == M::TOPIC) {
            Some(i) => i,
            None => {
                let r = registration::<M>(self.format);
                if let Some(live) = self.live.as_mut() {
                    live.add(&r)?;
                }
                self.thread()?.register(r)?;
                self.topics.push(M::TOPIC);
                self.topics.len() - 1
            }
        };
        u16::try_from(slot).map_err(|_| SimError::Log("too many channels".to_string()))
    }

    fn thread(&self) -> Result<&WriterThread> {
        self.thread
            .as_ref()
            .ok_or_else(|| SimError::Log("the log is finished".to_string()))
    }

    /// Appends one message, encoded by `encode`, on a registered topic; hands the batch
    /// to the writer thread when it is full.
    fn push(
        &mut self,
        topic: &str,
        log_time: u64,
        encode: impl FnOnce(&mut Vec<u8>) -> Result<()>,
    ) -> Result<()> {
        let Some(slot) = self.topics.iter().position(|t| *t == topic) else {
            return Err(SimError::Log(format!("no channel for {topic}")));
        };
        let slot = u16::try_from(slot).map_err(|_| SimError::Log("too many channels".into()))?;
        self.push_slot(slot, log_time, encode)
    }

    fn push_slot(
        &mut self,
        slot: u16,
        log_time: u64,
        encode: impl FnOnce(&mut Vec<u8>) -> Result<()>,
    ) -> Result<()> {
        let start = self.batch.data.len();
        if let Err(e) = encode(&mut self.batch.data) {
            self.batch.data.truncate(start);
            return Err(e);
        }
        if let Some(live) = self.live.as_mut() {
            if let Some(data) = self.batch.data.get(start..) {
                live.publish(usize::from(slot), log_time, data);
            }
        }
        self.batch.entries.push(Entry {
            slot,
            log_time,
            end: self.batch.data.len(),
        });
        self.messages += 1;
        if self.batch.data.len() >= BATCH_BYTES {
            self.hand_over()?;
        }
        Ok(())
    }

    /// Hands the current batch to the writer thread.
    fn hand_over(&mut self) -> Result<()> {
        if self.batch.entries.is_empty() {
            return Ok(());
        }
        let thread = self
            .thread
            .as_ref()
            .ok_or_else(|| SimError::Log("the log is finished".to_string()))?;
        let batch = std::mem::replace(&mut self.batch, thread.empty_batch());
        thread.messages(batch)
    }

    /// Writes one message on its topic, stamped with its sim time (and, in a protobuf log,
    /// the 3-D scene's frames it moves: the truth moves the deck and the vehicle, the
    /// reference its marker).
    pub fn write<M: LogMessage>(&mut self, msg: &M) -> Result<()> {
        let log_time = to_nanos(msg.time())?;
        let slot = self.slot_of::<M>()?;
        let format = self.format;
        self.push_slot(slot, log_time, |buf| {
            match format {
                LogFormat::Json => serde_json::to_writer(buf, msg)?,
                LogFormat::Protobuf => msg.encode_proto(buf),
            }
            Ok(())
        })?;
        if let Some(mut frames) = self.scene.take() {
            let written = match frames.update(msg.moves(), log_time) {
                Some(tf) => self.push(log_scene::TF_TOPIC, log_time, |buf| {
                    buf.extend_from_slice(tf);
                    Ok(())
                }),
                None => Ok(()),
            };
            self.scene = Some(frames);
            written?;
        }
        Ok(())
    }

    /// Closes the current chunk and flushes it to the file: everything written so far
    /// survives a crash (readable with [`recover_log`]). Reports a write error of the
    /// writer thread.
    pub fn flush(&mut self) -> Result<()> {
        self.hand_over()?;
        self.thread()?.flush()
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.messages
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Writes the summary and footer and flushes the file. Call it on every exit path.
    pub fn finish(mut self) -> Result<LogSummary> {
        self.hand_over()?;
        let thread = self
            .thread
            .take()
            .ok_or_else(|| SimError::Log("the log is finished".to_string()))?;
        let chunks = thread.finish()?;
        Ok(LogSummary {
            path: std::mem::take(&mut self.path),
            messages: self.messages,
            chunks,
        })
    }
}

impl Drop for Logger {
    /// Dropped without [`Logger::finish`]: the messages so far are handed over and the
    /// writer thread still finishes the file; an error is lost.
    fn drop(&mut self) {
        if self.thread.is_some() {
            let _ = self.hand_over();
        }
    }
}

/// `M`'s schema and channel in `format`.
fn registration<M: LogMessage>(format: LogFormat) -> Registration {
    match format {
        LogFormat::Json => Registration {
            topic: M::TOPIC.to_string(),
            schema_name: M::SCHEMA_NAME.to_string(),
            schema_encoding: "jsonschema".to_string(),
            schema: M::SCHEMA.as_bytes().to_vec(),
            message_encoding: "json".to_string(),
        },
        LogFormat::Protobuf => Registration {
            topic: M::TOPIC.to_string(),
            schema_name: format!("{}.{}", log_proto::PACKAGE, M::PROTO_NAME),
            schema_encoding: "protobuf".to_string(),
            schema: log_proto::file_descriptor_set::<M>(),
            message_encoding: "protobuf".to_string(),
        },
    }
}

/// Topic → its messages as JSON values, in file order.
pub type Topics = BTreeMap<String, Vec<serde_json::Value>>;

fn collect(buf: &[u8], lenient: bool) -> Result<(Topics, bool)> {
    let mut topics = Topics::new();
    let stream =
        mcap::MessageStream::new_with_options(buf, mcap::read::Options::IgnoreEndMagic.into())?;
    for msg in stream {
        let msg = match msg {
            Ok(m) => m,
            Err(_) if lenient => return Ok((topics, false)),
            Err(e) => return Err(e.into()),
        };
        let value: serde_json::Value = match msg.channel.message_encoding.as_str() {
            "json" => serde_json::from_slice(&msg.data)?,
            "protobuf" => {
                // The quadland topics; Foxglove's scene topics are for Foxglove.
                let Some(fields) = msg
                    .channel
                    .schema
                    .as_ref()
                    .and_then(|s| proto_fields(&s.name))
                else {
                    continue;
                };
                log_proto::decode_to_json(fields, &msg.data)?
            }
            other => {
                return Err(SimError::Log(format!(
                    "topic {}: message encoding {other:?} is neither json nor protobuf",
                    msg.channel.topic
                )));
            }
        };
        topics
            .entry(msg.channel.topic.clone())
            .or_default()
            .push(value);
    }
    Ok((topics, true))
}

/// Reads every message of a finished log, JSON or protobuf: topic → messages (JSON
/// values), in file order. The 3-D scene topics (`/tf`, `/scene`) are left out.
pub fn read_log(path: impl AsRef<Path>) -> Result<Topics> {
    let buf = std::fs::read(path)?;
    mcap::read::footer(&buf)?;
    Ok(collect(&buf, false)?.0)
}

/// Reads what it can of a log that may have been cut short (no `finish`): the messages of
/// every complete chunk, and `true` if the file was whole.
pub fn recover_log(path: impl AsRef<Path>) -> Result<(Topics, bool)> {
    let buf = std::fs::read(path)?;
    let whole = mcap::read::footer(&buf).is_ok();
    let (topics, clean) = collect(&buf, true)?;
    Ok((topics, whole && clean))
}

/// Topic → field → column: the messages of `topics` laid out by field (a field missing in
/// a message becomes `null`), for plotting and the Python bindings.
pub fn to_columns(topics: &Topics) -> BTreeMap<String, BTreeMap<String, Vec<serde_json::Value>>> {
    let mut out = BTreeMap::new();
    for (topic, msgs) in topics {
        let mut cols: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
        for msg in msgs {
            if let Some(obj) = msg.as_object() {
                for k in obj.keys() {
                    cols.entry(k.clone()).or_default();
                }
            }
        }
        for (k, col) in cols.iter_mut() {
            col.extend(
                msgs.iter()
                    .map(|m| m.get(k).cloned().unwrap_or(serde_json::Value::Null)),
            );
        }
        out.insert(topic.clone(), cols);
    }
    out
}

/// The metadata and attachments of a log.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LogInfo {
    /// The entries of the `"quadland"` metadata record (scenario, seed, version, ...).
    pub metadata: BTreeMap<String, String>,
    /// Attachments, name → bytes (the scenario is `scenario.toml`).
    pub attachments: BTreeMap<String, Vec<u8>>,
}

/// The `"quadland"` metadata record and the attachments of a finished log.
pub fn read_log_info(path: impl AsRef<Path>) -> Result<LogInfo> {
    let buf = std::fs::read(path)?;
    let summary = mcap::Summary::read(&buf)?
        .ok_or_else(|| SimError::Log("the log has no summary (not finished?)".to_string()))?;
    let mut info = LogInfo::default();
    for idx in summary
        .metadata_indexes
        .iter()
        .filter(|i| i.name == METADATA_NAME)
    {
        info.metadata
            .extend(mcap::read::metadata(&buf, idx)?.metadata);
    }
    for idx in &summary.attachment_indexes {
        let a = mcap::read::attachment(&buf, idx)?;
        info.attachments.insert(a.name, a.data.into_owned());
    }
    Ok(info)
}
