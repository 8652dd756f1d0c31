//! The log's writer thread. The [`Logger`](crate::log::Logger) encodes each message into
//! a batch on the simulation's thread (tens of nanoseconds); this thread owns the MCAP
//! writer and does the rest (records, chunking, compression, CRCs, indexes, the file), so
//! that a logged run costs little more than an unlogged one on a machine with a core to
//! spare. Jobs are taken in order: a channel registered at run time precedes its messages.
//!
//! A write error stops the thread's writing; it is reported by the next
//! [`WriterThread::flush`] or by [`WriterThread::finish`].

use crate::error::{Result, SimError};
use mcap::Writer;
use mcap::records::MessageHeader;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::thread::JoinHandle;

/// The file writer the thread owns.
pub(crate) type McapFile = Writer<BufWriter<File>>;

/// Bytes of encoded messages per batch handed to the thread.
pub(crate) const BATCH_BYTES: usize = 256 * 1024;
/// Batches in flight before the simulation waits for the writer.
const QUEUE: usize = 4;

/// One message of a batch: its channel (registration order), time, and where its bytes end.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Entry {
    pub slot: u16,
    pub log_time: u64,
    pub end: usize,
}

/// Encoded messages, back to back, and where each ends.
#[derive(Debug, Default)]
pub(crate) struct Batch {
    pub data: Vec<u8>,
    pub entries: Vec<Entry>,
}

impl Batch {
    pub(crate) fn with_capacity() -> Self {
        Self {
            data: Vec::with_capacity(BATCH_BYTES + 4096),
            entries: Vec::with_capacity(BATCH_BYTES / 32),
        }
    }
}

/// A schema and a channel to add.
#[derive(Debug, Clone)]
pub(crate) struct Registration {
    pub topic: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    pub message_encoding: String,
}

enum Job {
    Messages(Batch),
    Register(Registration),
    /// Close the current chunk, flush the file, and answer.
    Flush(SyncSender<Result<()>>),
}

/// The writer and its channels (ids and sequence numbers by registration order).
pub(crate) struct Sink {
    writer: McapFile,
    ids: Vec<u16>,
    sequences: Vec<u32>,
}

impl Sink {
    pub(crate) fn new(writer: McapFile) -> Self {
        Self {
            writer,
            ids: Vec::new(),
            sequences: Vec::new(),
        }
    }

    pub(crate) fn register(&mut self, r: &Registration) -> Result<()> {
        let schema_id = self
            .writer
            .add_schema(&r.schema_name, &r.schema_encoding, &r.schema)?;
        let id =
            self.writer
                .add_channel(schema_id, &r.topic, &r.message_encoding, &BTreeMap::new())?;
        self.ids.push(id);
        self.sequences.push(0);
        Ok(())
    }

    fn write(&mut self, batch: &Batch) -> Result<()> {
        let mut start = 0;
        for e in &batch.entries {
            let slot = usize::from(e.slot);
            let (Some(&channel_id), Some(seq), Some(data)) = (
                self.ids.get(slot),
                self.sequences.get_mut(slot),
                batch.data.get(start..e.end),
            ) else {
                return Err(SimError::Log(format!("message for unknown channel {slot}")));
            };
            *seq = seq.wrapping_add(1);
            let header = MessageHeader {
                channel_id,
                sequence: *seq,
                log_time: e.log_time,
                publish_time: e.log_time,
            };
            self.writer.write_to_known_channel(&header, data)?;
            start = e.end;
        }
        Ok(())
    }

    /// Writes the summary and the footer and flushes the file; the number of chunks.
    fn finish(mut self) -> Result<usize> {
        let summary = self.writer.finish()?;
        let file = self.writer.into_inner();
        file.into_inner()
            .map_err(|e| SimError::Io(e.into_error()))?;
        Ok(summary.chunk_indexes.len())
    }
}

fn run(mut sink: Sink, jobs: Receiver<Job>, spare: SyncSender<Batch>) -> Result<usize> {
    let mut failed: Option<SimError> = None;
    for job in jobs {
        match job {
            Job::Messages(mut batch) if failed.is_none() => {
                failed = sink.write(&batch).err();
                // Back to the logger, its memory already paged in.
                batch.data.clear();
                batch.entries.clear();
                let _ = spare.try_send(batch);
            }
            Job::Register(r) if failed.is_none() => failed = sink.register(&r).err(),
            Job::Flush(ack) => {
                let res = match failed.take() {
                    Some(e) => {
                        let msg = e.to_string();
                        failed = Some(SimError::Log(msg.clone()));
                        Err(SimError::Log(msg))
                    }
                    None => sink.writer.flush().map_err(SimError::from),
                };
                let _ = ack.send(res);
            }
            _ => {} // after an error: drained, reported at the next flush or the finish
        }
    }
    match failed {
        Some(e) => Err(e),
        None => sink.finish(),
    }
}

/// The thread and its queue.
pub(crate) struct WriterThread {
    tx: Option<SyncSender<Job>>,
    /// Written batches, for reuse.
    spare: Receiver<Batch>,
    handle: Option<JoinHandle<Result<usize>>>,
}

impl WriterThread {
    /// Starts the thread on `sink` (its channels registered).
    pub(crate) fn spawn(sink: Sink) -> Result<Self> {
        let (tx, rx) = mpsc::sync_channel(QUEUE);
        let (spare_tx, spare) = mpsc::sync_channel(QUEUE + 1);
        let handle = std::thread::Builder::new()
            .name("quadland-log".into())
            .spawn(move || run(sink, rx, spare_tx))?;
        Ok(Self {
            tx: Some(tx),
            spare,
            handle: Some(handle),
        })
    }

    fn send(&self, job: Job) -> Result<()> {
        self.tx
            .as_ref()
            .and_then(|tx| tx.send(job).ok())
            .ok_or_else(|| SimError::Log("the log's writer thread has stopped".to_string()))
    }

    /// Queues a batch.
    pub(crate) fn messages(&self, batch: Batch) -> Result<()> {
        self.send(Job::Messages(batch))
    }

    /// An empty batch: a written one back from the thread, or a new one.
    pub(crate) fn empty_batch(&self) -> Batch {
        self.spare
            .try_recv()
            .unwrap_or_else(|_| Batch::with_capacity())
    }

    /// Queues a channel registration.
    pub(crate) fn register(&self, r: Registration) -> Result<()> {
        self.send(Job::Register(r))
    }

    /// Waits until everything queued is written and the file flushed.
    pub(crate) fn flush(&self) -> Result<()> {
        let (ack, done) = mpsc::sync_channel(1);
        self.send(Job::Flush(ack))?;
        done.recv()
            .map_err(|_| SimError::Log("the log's writer thread has stopped".to_string()))?
    }

    /// Ends the queue, waits for the thread to write the summary and the footer; the
    /// number of chunks.
    pub(crate) fn finish(mut self) -> Result<usize> {
        self.join()
    }

    fn join(&mut self) -> Result<usize> {
        drop(self.tx.take());
        match self.handle.take() {
            Some(h) => h
                .join()
                .map_err(|_| SimError::Log("the log's writer thread panicked".to_string()))?,
            None => Err(SimError::Log("the log was already finished".to_string())),
        }
    }
}

impl Drop for WriterThread {
    /// A logger dropped without `finish` (an error path, a panic unwinding) still gets a
    /// whole file; the error, if any, is lost.
    fn drop(&mut self) {
        if self.handle.is_some() {
            let _ = self.join();
        }
    }
}
