// A sim run's live view (`run --live`) read by @foxglove/ws-protocol's client (Foxglove's own
// client library) over the `ws` WebSocket package: serverInfo and the advertised channels, then
// subscriptions to /map, /cmd_vel and /camera/left, each receiving messages decoded as Foxglove
// would (images at the camera's size, /cmd_vel's fields). A second client subscribes to
// /camera/left and then stops reading until the run ends, so that the server drops its oldest
// messages; the shell script checks from summary.json that the run did not notice.
//   node live_view_test.mjs ws://127.0.0.1:PORT WIDTH HEIGHT   (NODE_PATH: the npm packages)
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH ?? ".", "x.js"));
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const [url, width, height] = [process.argv[2], Number(process.argv[3]), Number(process.argv[4])];
const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};
let done = false;
setTimeout(() => {
  if (!done) fail("not every topic within 120 s");
}, 120000).unref();

// The slow client: subscribes to the images, reads for a second, then never again. The run's 230
// images (about 94 MB) exceed its queue and the socket buffers whatever the machine's speed; the
// shell script ends this process when the run has ended.
const slowWs = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const slow = new FoxgloveClient({ ws: slowWs });
slow.on("advertise", (channels) => {
  const cam = channels.find((c) => c.topic === "/camera/left");
  if (!cam) fail("no /camera/left advertised");
  slow.subscribe(cam.id);
  setTimeout(() => slowWs._socket.pause(), 1000);
});
slow.on("message", () => {});
slow.on("error", () => {});
slow.on("close", () => {
  if (!done) fail("the slow client was disconnected before the main client was done");
  process.exit(0);
});
setInterval(() => {}, 1000);  // a paused socket alone does not keep node running

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const want = { "/map": 1, "/cmd_vel": 5, "/camera/left": 3 };
const bySubscription = new Map();
const counts = new Map();
let info = null;
client.on("serverInfo", (i) => {
  info = i;
});
client.on("advertise", (channels) => {
  for (const t of Object.keys(want)) {
    const c = channels.find((ch) => ch.topic === t);
    if (!c) fail(`no ${t} advertised (got ${channels.map((ch) => ch.topic).join(", ")})`);
    if (c.encoding !== "json" || c.schemaEncoding !== "jsonschema" || !c.schemaName || !JSON.parse(c.schema).properties) {
      fail(`${t}: encoding ${c.encoding}, schema ${c.schemaName} (${c.schemaEncoding})`);
    }
    bySubscription.set(client.subscribe(c.id), t);
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (done) return;
  const t = bySubscription.get(subscriptionId);
  if (!t) fail(`a message for subscription ${subscriptionId}, which was never made`);
  const body = JSON.parse(new TextDecoder().decode(data));
  if (t === "/camera/left") {
    if (body.width !== width || body.height !== height || body.encoding !== "mono8") fail(`/camera/left ${body.width}x${body.height}`);
    if (Buffer.from(body.data, "base64").length !== width * height) fail("/camera/left pixel bytes");
  } else if (t === "/cmd_vel") {
    if (typeof body.linear_mps !== "number" || body.wheel_turns_s.length !== 2) fail(`/cmd_vel ${JSON.stringify(body)}`);
  } else if (!(body.column_count > 0) || Buffer.from(body.data, "base64").length === 0) {
    fail("/map cells");
  }
  if (typeof timestamp !== "bigint" || timestamp <= 0n) fail(`${t}: timestamp ${timestamp}`);
  counts.set(t, (counts.get(t) ?? 0) + 1);
  if (Object.entries(want).every(([k, n]) => (counts.get(k) ?? 0) >= n)) {
    if (!info || info.name !== "stereonav") fail("no serverInfo");
    console.log(`ok: ${[...counts].map(([k, n]) => `${k} ${n}`).join(", ")} (server ${info.name})`);
    done = true;
    client.close();
  }
});
client.on("error", (e) => fail(`client: ${e.message}`));
