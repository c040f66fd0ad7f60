//! A Foxglove viewer for the tests: a plain tungstenite WebSocket client speaking the
//! Foxglove WebSocket protocol (the SDK's subprotocol `foxglove.sdk.v1`: advertise, subscribe,
//! binary message frames).

use braver_io::mcap_log::CHANNELS;
use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::Duration;
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

pub type Socket = WebSocket<TcpStream>;

/// Connects with Foxglove's subprotocol, waits for the advertisement of every log channel and
/// subscribes to each; returns the socket and each subscription's topic.
pub fn subscribe(port: u16) -> (Socket, BTreeMap<u32, String>) {
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let mut request = format!("ws://127.0.0.1:{port}/")
        .into_client_request()
        .unwrap();
    request
        .headers_mut()
        .insert("Sec-WebSocket-Protocol", "foxglove.sdk.v1".parse().unwrap());
    let (mut socket, response) = tungstenite::client(request, stream).unwrap();
    assert_eq!(
        response.headers()["Sec-WebSocket-Protocol"],
        "foxglove.sdk.v1"
    );
    let mut advertised: BTreeMap<u64, serde_json::Value> = BTreeMap::new();
    while advertised.len() < CHANNELS.len() {
        let Message::Text(text) = socket.read().unwrap() else {
            continue;
        };
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if v["op"] == "advertise" {
            for c in v["channels"].as_array().unwrap() {
                advertised.insert(c["id"].as_u64().unwrap(), c.clone());
            }
        }
    }
    let mut topics = BTreeMap::new();
    let mut subscriptions = Vec::new();
    for (i, (id, c)) in advertised.iter().enumerate() {
        let topic = c["topic"].as_str().unwrap();
        let ours = CHANNELS.iter().find(|k| k.topic == topic).unwrap();
        assert_eq!(c["schemaName"], ours.schema_name);
        assert_eq!(
            (&c["encoding"], &c["schemaEncoding"]),
            (&"json".into(), &"jsonschema".into())
        );
        let schema: serde_json::Value =
            serde_json::from_str(c["schema"].as_str().unwrap()).unwrap();
        assert_eq!(schema["title"], ours.schema_name);
        topics.insert(i as u32 + 1, topic.to_string());
        subscriptions.push(serde_json::json!({ "id": i + 1, "channelId": id }));
    }
    let sub = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
    socket.send(Message::text(sub.to_string())).unwrap();
    (socket, topics)
}

/// One message frame: topic, log time, payload.
pub type Frame = (String, u64, Vec<u8>);

/// Reads message frames until the server closes the connection.
pub fn read_until_closed(socket: &mut Socket, topics: &BTreeMap<u32, String>) -> Vec<Frame> {
    let mut frames = Vec::new();
    loop {
        match socket.read() {
            Ok(Message::Binary(b)) => {
                // op 0x01 message data: u32 subscription, u64 log time, payload.
                assert_eq!(b[0], 1, "binary op");
                let sub = u32::from_le_bytes(b[1..5].try_into().unwrap());
                let t = u64::from_le_bytes(b[5..13].try_into().unwrap());
                frames.push((topics[&sub].clone(), t, b[13..].to_vec()));
            }
            Ok(Message::Close(_)) => break,
            Ok(_) => {}
            Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => break,
            Err(tungstenite::Error::Protocol(
                tungstenite::error::ProtocolError::ResetWithoutClosingHandshake,
            )) => break,
            Err(e) => panic!("viewer: {e}"),
        }
    }
    frames
}
