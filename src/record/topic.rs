//! A typed channel that encodes each message into one buffer of its own, reused.

use foxglove::{Context, Encode, PartialMetadata, RawChannel};
use std::marker::PhantomData;
use std::sync::Arc;

/// A channel of messages `T` (protobuf, with `T`'s schema) that encodes each message into
/// the topic's own buffer, kept from message to message, and logs the bytes. The SDK's
/// typed `Channel::log` computes the message's length and then encodes into a fresh
/// stack `SmallBytes`, through a capacity check for every varint byte: a third of the
/// recorder thread's encoding (docs/bench.md, "Recording"). Nothing is encoded while no
/// sink (file or live view) listens.
pub(crate) struct Topic<T> {
    channel: Arc<RawChannel>,
    buffer: Vec<u8>,
    message: PhantomData<fn(&T)>,
}

impl<T: Encode> Topic<T> {
    /// The channel `topic` in `context`.
    pub fn new(context: &Arc<Context>, topic: &str) -> Self {
        Self { channel: context.channel_builder(topic).build::<T>().into_inner(), buffer: vec![], message: PhantomData }
    }

    /// Logs `message` at log time `nanos` (ns).
    pub fn log(&mut self, message: &T, nanos: u64) {
        if !self.channel.has_sinks() {
            return;
        }
        self.buffer.clear();
        if message.encode(&mut self.buffer).is_ok() {
            self.channel.log_with_meta(&self.buffer, PartialMetadata::with_log_time(nanos));
        }
    }
}
