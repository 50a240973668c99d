//! The link's receive path (isolator-link: COBS, CRC-32, version byte, postcard `Request` and
//! `Response`) on any bytes, and its send path on any message.
//!
//! 1. Any bytes into the frame decoder, then into the body decoders of both directions:
//!    typed errors only, never a panic.
//! 2. Sync is never lost: after those bytes one valid frame decodes to its message.
//! 3. Round trip: any request and any response, framed and received, is the same message
//!    (compared by its bytes, so that NaN payloads count too).
//! 4. COBS alone: any buffer and claimed length decode in place without a panic, and any
//!    bytes encode and decode back to themselves.
#![no_main]

#[path = "link_common/mod.rs"]
mod link_common;

use arbitrary::Unstructured;
use isolator_link::{cobs, Decoder, Request, Response, MAX_FRAME, REQUEST_VARIANTS, RESPONSE_VARIANTS};
use libfuzzer_sys::fuzz_target;
use link_common::{frame, receive, request, response};

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let garbage_len = u.arbitrary_len::<u8>().unwrap_or(0);
    let garbage = u.bytes(garbage_len).unwrap_or(&[]);

    // 1. Any bytes, as a device and as a host would read them.
    let mut device = Decoder::new();
    let mut host = Decoder::new();
    let _ = receive::<Request>(&mut device, garbage, REQUEST_VARIANTS);
    let _ = receive::<Response>(&mut host, garbage, RESPONSE_VARIANTS);

    // 2 and 3. A request and a response after the garbage: each decoder's last frame is it.
    let req = request(&mut u).unwrap_or(Request::Hello);
    let resp = response(&mut u).unwrap_or(Response::Ack(isolator_link::Ack {
        request: isolator_link::RequestKind::Hello,
        count: 0,
    }));
    let (req_wire, resp_wire) = (frame(&req), frame(&resp));
    let got = receive::<Request>(&mut device, &req_wire, REQUEST_VARIANTS);
    match got.last() {
        Some(Ok(r)) => assert_eq!(frame(r), req_wire, "{req:?} came back as {r:?}"),
        other => panic!("{req:?} after {} garbage bytes: received {other:?}", garbage.len()),
    }
    let got = receive::<Response>(&mut host, &resp_wire, RESPONSE_VARIANTS);
    match got.last() {
        Some(Ok(r)) => assert_eq!(frame(r), resp_wire, "{resp:?} came back as {r:?}"),
        other => panic!("{resp:?} after {} garbage bytes: received {other:?}", garbage.len()),
    }
    // A clean decoder gives exactly the one frame (the leading delimiter ends nothing).
    assert_eq!(
        receive::<Request>(&mut Decoder::new(), &req_wire, REQUEST_VARIANTS).len(),
        1
    );

    // 4. COBS on its own: the garbage as an encoded buffer with any claimed length, and as a
    // payload to round-trip.
    let mut buf = garbage.to_vec();
    let claimed = u.int_in_range(0..=buf.len() + 8).unwrap_or(0);
    if let Some(n) = cobs::decode_in_place(&mut buf, claimed) {
        assert!(n <= claimed.min(garbage.len()), "decoded {n} bytes from {claimed}");
    }
    let payload = &garbage[..garbage.len().min(MAX_FRAME)];
    let mut enc = vec![0u8; cobs::max_encoded_len(payload.len())];
    let n = cobs::encode(payload, &mut enc).expect("max_encoded_len is enough");
    assert!(!enc[..n].contains(&0));
    let m = cobs::decode_in_place(&mut enc, n).expect("own encoding decodes");
    assert_eq!(&enc[..m], payload);
});
