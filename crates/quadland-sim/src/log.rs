//! MCAP logs of a run: JSON messages with a JSON Schema per topic (Foxglove reads them:
//! `message_encoding = "json"`, schema encoding `"jsonschema"`).
//!
//! | topic        | message          |
//! |--------------|------------------|
//! | `/truth`     | [`TruthMsg`]     |
//! | `/sensors`   | [`SensorsMsg`]   |
//! | `/estimate`  | [`EstimateMsg`]  |
//! | `/reference` | [`ReferenceMsg`] |
//! | `/control`   | [`ControlMsg`]   |
//! | `/mode`      | [`ModeMsg`]      |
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
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A message type with its topic and JSON Schema.
pub trait LogMessage: Serialize {
    /// Topic name, e.g. `"/truth"`.
    const TOPIC: &'static str;
    /// Schema name, e.g. `"quadland.Truth"`.
    const SCHEMA_NAME: &'static str;
    /// The JSON Schema (draft 2020-12) of the message, as text.
    const SCHEMA: &'static str;
    /// Sim time of the message, s (≥ 0).
    fn time(&self) -> f64;
}

macro_rules! log_message {
    ($ty:ident, $topic:literal, $name:literal, $schema:expr) => {
        impl LogMessage for $ty {
            const TOPIC: &'static str = $topic;
            const SCHEMA_NAME: &'static str = $name;
            const SCHEMA: &'static str = $schema;
            fn time(&self) -> f64 {
                self.t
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

log_message!(TruthMsg, "/truth", "quadland.Truth", TRUTH_SCHEMA);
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
    REFERENCE_SCHEMA
);
log_message!(ControlMsg, "/control", "quadland.Control", CONTROL_SCHEMA);
log_message!(ModeMsg, "/mode", "quadland.Mode", MODE_SCHEMA);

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

/// Writer settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogOptions {
    /// Target uncompressed chunk size, bytes (default 64 KiB: a few seconds of a 50 Hz
    /// run, the most an interrupted run can lose when not finished).
    pub chunk_size: u64,
    /// zstd level (default 0: zstd's default, 3).
    pub compression_level: u32,
}

impl Default for LogOptions {
    fn default() -> Self {
        Self {
            chunk_size: 64 * 1024,
            compression_level: 0,
        }
    }
}

struct ChannelSlot {
    topic: &'static str,
    id: u16,
    sequence: u32,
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
/// six topics of this module (and at first use for any other [`LogMessage`]).
pub struct Logger {
    writer: Writer<BufWriter<File>>,
    channels: Vec<ChannelSlot>,
    path: PathBuf,
    messages: u64,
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
        let path = path.as_ref().to_path_buf();
        let file = BufWriter::new(File::create(&path)?);
        let mut writer = WriteOptions::new()
            .profile("")
            .compression(Some(Compression::Zstd))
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
        let mut logger = Self {
            writer,
            channels: Vec::with_capacity(8),
            path,
            messages: 0,
        };
        for (topic, name, schema) in TOPICS {
            logger.register(topic, name, schema)?;
        }
        Ok(logger)
    }

    fn register(&mut self, topic: &'static str, name: &str, schema: &str) -> Result<usize> {
        let schema_id = self
            .writer
            .add_schema(name, "jsonschema", schema.as_bytes())?;
        let id = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())?;
        self.channels.push(ChannelSlot {
            topic,
            id,
            sequence: 0,
        });
        Ok(self.channels.len() - 1)
    }

    /// Writes one message on its topic, stamped with its sim time.
    pub fn write<M: LogMessage>(&mut self, msg: &M) -> Result<()> {
        let log_time = to_nanos(msg.time())?;
        let data = serde_json::to_vec(msg)?;
        let slot = match self.channels.iter().position(|c| c.topic == M::TOPIC) {
            Some(i) => i,
            None => self.register(M::TOPIC, M::SCHEMA_NAME, M::SCHEMA)?,
        };
        let Some(ch) = self.channels.get_mut(slot) else {
            return Err(SimError::Log(format!("no channel for {}", M::TOPIC)));
        };
        ch.sequence = ch.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id: ch.id,
            sequence: ch.sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer.write_to_known_channel(&header, &data)?;
        self.messages += 1;
        Ok(())
    }

    /// Closes the current chunk and flushes it to the file: everything written so far
    /// survives a crash (readable with [`recover_log`]).
    pub fn flush(&mut self) -> Result<()> {
        self.writer.flush()?;
        Ok(())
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
        let summary = self.writer.finish()?;
        let chunks = summary.chunk_indexes.len();
        let file = self.writer.into_inner();
        file.into_inner()
            .map_err(|e| SimError::Io(e.into_error()))?;
        Ok(LogSummary {
            path: self.path,
            messages: self.messages,
            chunks,
        })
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
        let value: serde_json::Value = serde_json::from_slice(&msg.data)?;
        topics
            .entry(msg.channel.topic.clone())
            .or_default()
            .push(value);
    }
    Ok((topics, true))
}

/// Reads every message of a finished log: topic → messages (JSON values), in file order.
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
