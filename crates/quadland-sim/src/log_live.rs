//! A run served live over the Foxglove WebSocket protocol (`quadland run --live`), with
//! the `foxglove` crate's server on localhost: every topic of the log, the same schemas
//! and the same encoded messages, paced to `speed` × wall-clock time. Open
//! `ws://127.0.0.1:<port>` in Foxglove (*Open connection → Foxglove WebSocket*) with the
//! layout `docs/foxglove-layout.json`.
//!
//! Message times are the sim time from 0, as in the file. The 3-D scene's entities are
//! sent again every [`SCENE_REPEAT_NS`] of sim time, so that a viewer who connects late
//! still sees the deck and the vehicle.

use crate::error::{Result, SimError};
use crate::log_writer::Registration;
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{ChannelBuilder, Context, PartialMetadata, RawChannel, Schema, WebSocketServer};
use std::collections::HashSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How often the scene's entities are re-sent to viewers, ns of sim time.
pub const SCENE_REPEAT_NS: u64 = 1_000_000_000;
/// The longest [`LiveOptions::wait_for_viewer`] waits, s.
pub const WAIT_LIMIT_S: u64 = 60;

/// Settings of the live view.
#[derive(Debug, Clone, Copy)]
pub struct LiveOptions {
    /// Called with the port once the server listens (the CLI prints the address).
    pub announce: Option<fn(u16)>,
    /// TCP port on 127.0.0.1 (0: any free port; [`Live::port`] says which).
    pub port: u16,
    /// Sim seconds per wall-clock second (> 0; infinite: as fast as the run goes).
    pub speed: f64,
    /// Before the first message, wait (up to [`WAIT_LIMIT_S`]) for a viewer subscribed to
    /// every topic, so that it sees the whole run.
    pub wait_for_viewer: bool,
}

impl Default for LiveOptions {
    fn default() -> Self {
        Self {
            announce: None,
            port: 8765,
            speed: 1.0,
            wait_for_viewer: false,
        }
    }
}

impl LiveOptions {
    /// Checks `speed`.
    pub fn validate(&self) -> Result<()> {
        if self.speed > 0.0 && !self.speed.is_nan() {
            Ok(())
        } else {
            Err(SimError::Log(format!(
                "live speed {}: must be > 0 (sim seconds per wall-clock second; inf: no pacing)",
                self.speed
            )))
        }
    }
}

/// Counts the channels some viewer subscribes to.
#[derive(Default)]
struct Subscriptions {
    channels: Mutex<HashSet<u64>>,
    count: AtomicUsize,
}

impl ServerListener for Subscriptions {
    fn on_subscribe(&self, _client: Client, channel: ChannelView) {
        if let Ok(mut set) = self.channels.lock() {
            set.insert(u64::from(channel.id()));
            self.count.store(set.len(), Ordering::SeqCst);
        }
    }
}

/// The server, one channel per log channel (same order), and the pacing clock.
pub struct Live {
    _context: Arc<Context>,
    server: Option<foxglove::WebSocketServerHandle>,
    channels: Vec<Arc<RawChannel>>,
    subscriptions: Arc<Subscriptions>,
    options: LiveOptions,
    /// Wall-clock time of sim time 0 (set by the first message).
    start: Option<Instant>,
    /// The scene's entities, its channel, and when they were last sent.
    scene: Option<(usize, Vec<u8>, u64)>,
}

impl std::fmt::Debug for Live {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Live")
            .field("port", &self.port())
            .field("options", &self.options)
            .finish_non_exhaustive()
    }
}

/// Messages the live server queues per client before it drops the oldest.
const LIVE_BACKLOG: usize = 65_536;

impl Live {
    /// Starts the server on 127.0.0.1 and advertises the log's channels. `options` are
    /// validated by the caller (the logger, before it creates its file).
    pub(crate) fn start(options: LiveOptions, registrations: &[Registration]) -> Result<Self> {
        let context = Context::new();
        let mut channels = Vec::with_capacity(registrations.len());
        for r in registrations {
            channels.push(Self::start_channel(&context, r)?);
        }
        let subscriptions = Arc::new(Subscriptions::default());
        let server = WebSocketServer::new()
            .name("quadland")
            // The server drops a client's oldest messages beyond its backlog. Its default,
            // 1 024, is 37 ms of a 100 Hz run's seven topics at `--speed 40`: a viewer on a
            // loaded machine fell behind by more and missed steps. 65 536 is 2.3 s of that
            // (at most ≈ 20 MB queued).
            .message_backlog_size(LIVE_BACKLOG)
            .bind("127.0.0.1", options.port)
            .context(&context)
            .listener(subscriptions.clone())
            .start_blocking()
            .map_err(|e| {
                SimError::Log(format!(
                    "live view: cannot serve on 127.0.0.1:{}: {e}",
                    options.port
                ))
            })?;
        if let Some(announce) = options.announce {
            announce(server.port());
        }
        Ok(Self {
            _context: context,
            server: Some(server),
            channels,
            subscriptions,
            options,
            start: None,
            scene: None,
        })
    }

    /// The port served.
    pub fn port(&self) -> u16 {
        self.server.as_ref().map_or(0, |s| s.port())
    }

    /// Registers one more channel (a message type first logged during the run).
    pub(crate) fn add(&mut self, r: &Registration) -> Result<()> {
        let more = Self::start_channel(&self._context, r)?;
        self.channels.push(more);
        Ok(())
    }

    fn start_channel(context: &Arc<Context>, r: &Registration) -> Result<Arc<RawChannel>> {
        ChannelBuilder::new(r.topic.clone())
            .context(context)
            .message_encoding(r.message_encoding.clone())
            .schema(Schema::new(
                r.schema_name.clone(),
                r.schema_encoding.clone(),
                r.schema.clone(),
            ))
            .build_raw()
            .map_err(|e| SimError::Log(format!("live channel {}: {e}", r.topic)))
    }

    /// Keeps the scene's entities (channel `slot`) to re-send them.
    pub(crate) fn keep_scene(&mut self, slot: usize, data: &[u8]) {
        self.scene = Some((slot, data.to_vec(), 0));
    }

    /// With [`LiveOptions::wait_for_viewer`], waits until a viewer has subscribed to every
    /// channel (or [`WAIT_LIMIT_S`] passed).
    fn wait_for_viewer(&self) {
        if !self.options.wait_for_viewer {
            return;
        }
        let deadline = Instant::now() + Duration::from_secs(WAIT_LIMIT_S);
        while self.subscriptions.count.load(Ordering::SeqCst) < self.channels.len()
            && Instant::now() < deadline
        {
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Sends one message (channel `slot`, sim time `nanos`), first sleeping until its
    /// time at the chosen speed.
    pub(crate) fn publish(&mut self, slot: usize, nanos: u64, data: &[u8]) {
        let start = match self.start {
            Some(s) => s,
            None => {
                self.wait_for_viewer();
                *self.start.insert(Instant::now())
            }
        };
        if self.options.speed.is_finite() {
            let due = start + Duration::from_secs_f64(nanos as f64 * 1e-9 / self.options.speed);
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
        if let Some((scene_slot, scene, last)) = self.scene.as_mut() {
            if nanos >= last.saturating_add(SCENE_REPEAT_NS) {
                *last = nanos;
                if let Some(ch) = self.channels.get(*scene_slot) {
                    ch.log_with_meta(scene, PartialMetadata::with_log_time(nanos));
                }
            }
        }
        if let Some(ch) = self.channels.get(slot) {
            ch.log_with_meta(data, PartialMetadata::with_log_time(nanos));
        }
    }
}

impl Drop for Live {
    fn drop(&mut self) {
        if let Some(server) = self.server.take() {
            // Lets the viewers receive what was sent, then closes the connections.
            std::thread::sleep(Duration::from_millis(200));
            let _ = server.stop();
        }
    }
}
