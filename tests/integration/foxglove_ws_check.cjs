// foxglove_ws_test's client: Foxglove's own @foxglove/ws-protocol client (over `ws`) connects to
// tentacle-web as Foxglove and Lichtblick do, waits for every channel the server advertises,
// subscribes to the topics named on the command line, counts what arrives for SECONDS, and
// decodes the first messages of each with @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization from the advertised schema alone. Prints one JSON report;
// exit 1 with the reason when it cannot connect or a subscribed topic is not advertised.
//   NODE_PATH=build/npm/node_modules node foxglove_ws_check.cjs URL SECONDS TOPIC...
"use strict";
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

const [url, secondsText, ...topics] = process.argv.slice(2);
const seconds = Number(secondsText);
const kDecoded = 20; // messages decoded per topic

function fail(why) {
  console.log(JSON.stringify({ error: why }));
  process.exit(1);
}

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const report = { serverInfo: null, channels: [], statuses: [], topics: {} };
const channels = new Map(); // id -> channel
const bySubscription = new Map(); // subscription id -> per-topic state
let subscribed = false;

client.on("error", (error) => fail(`connection: ${error && error.message ? error.message : error}`));
client.on("close", (event) => {
  if (!subscribed) fail(`closed before subscribing (${event && event.code})`);
});
client.on("serverInfo", (info) => {
  report.serverInfo = { name: info.name, capabilities: info.capabilities };
});
client.on("status", (status) => report.statuses.push(status));
client.on("advertise", (list) => {
  for (const channel of list) {
    channels.set(channel.id, channel);
    report.channels.push({
      id: channel.id,
      topic: channel.topic,
      encoding: channel.encoding,
      schemaName: channel.schemaName,
      schemaEncoding: channel.schemaEncoding,
      schema: channel.schema,
    });
  }
  if (subscribed) return;
  const wanted = topics.map((topic) => [...channels.values()].find((c) => c.topic === topic));
  if (wanted.some((c) => c === undefined)) return; // more advertisements may follow
  subscribed = true;
  clearTimeout(noAdvertisement);
  for (const channel of wanted) {
    const reader = new MessageReader(channel.schemaName, parseIDL(channel.schema));
    const state = { channel, reader, count: 0, first: null, last: null, decoded: [], errors: [] };
    bySubscription.set(client.subscribe(channel.id), state);
  }
  setTimeout(finish, seconds * 1000);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const state = bySubscription.get(subscriptionId);
  if (state === undefined) return;
  state.count += 1;
  if (state.first === null) state.first = timestamp;
  state.last = timestamp;
  if (state.decoded.length + state.errors.length < kDecoded) {
    try {
      const message = state.reader.readMessage(data);
      state.decoded.push({
        source_id: message.header.source_id,
        sequence_number: Number(message.header.sequence_number),
        channel_count: message.channel_count,
      });
    } catch (error) {
      state.errors.push(String(error));
    }
  }
});

function finish() {
  for (const state of bySubscription.values()) {
    const spanS = state.count > 1 ? Number(state.last - state.first) / 1e9 : 0;
    report.topics[state.channel.topic] = {
      count: state.count,
      span_s: spanS,
      rate_hz: spanS > 0 ? (state.count - 1) / spanS : 0,
      decoded: state.decoded,
      errors: state.errors,
    };
  }
  console.log(JSON.stringify(report));
  client.close();
  process.exit(0);
}

const noAdvertisement = setTimeout(
  () => fail(`no advertisement of ${topics.join(", ")} within 20 s`),
  20000,
);
