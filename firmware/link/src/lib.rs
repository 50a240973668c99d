//! # isolator-link
//!
//! The messages between the isolator firmware and its host, and how they travel over a UART.
//!
//! A frame on the wire is `0x00`, then COBS(`version` · postcard(message) · CRC-32 LE), then
//! `0x00`. The leading delimiter resynchronises a receiver after line noise; empty frames are
//! ignored. The version byte sits outside postcard, so a frame of another protocol version is
//! recognised (and answered with an error) before its body is interpreted. postcard encodes
//! enum variants by their index: new variants and fields are only ever *appended*, and any
//! change to the encoding bumps [`PROTOCOL_VERSION`].
//!
//! `no_std`, no allocation: every buffer is a fixed-size array or a `heapless` container, and
//! every decoder path returns an error instead of panicking.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(any(test, feature = "std"))]
extern crate std;

pub mod builds;
pub mod cobs;
pub mod crc;
pub mod frame;
pub mod messages;

pub use frame::{
    decode_body, encode_frame, frame_bytes, DecodeError, Decoder, FrameError, MAX_FRAME, MAX_PAYLOAD, MAX_WIRE,
};
pub use messages::*;

/// Version of the wire protocol, the first byte of every frame's payload.
pub const PROTOCOL_VERSION: u8 = 2;
