// A sim run's --record file read with the @mcap/core indexed reader (as Foxglove's tools read it),
// checked against that run's summary.json and against Foxglove's own JSON schemas
// (@foxglove/schemas): every topic there, images at the camera's size, one /cmd_vel per setpoint
// sent, every CAN frame sent and received, no allocation after init, each foxglove.* message
// carrying exactly its schema's required fields; the setup metadata replay needs. With the replay's
// recording, its /cmd_vel messages equal the run's, one by one, bytes and times.
//   node recorded_run_test.mjs RUN.mcap SUMMARY.json [REPLAY.mcap]   (NODE_PATH: the npm packages)
import { open, readFile } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH ?? ".", "x.js"));
const { McapIndexedReader } = require("@mcap/core");
const fzstd = require("fzstd");
const foxglove = require("@foxglove/schemas/jsonschema");

const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};
const summary = JSON.parse(await readFile(process.argv[3], "utf8"));
const openIndexed = async (name) => {
  const file = await open(name, "r");
  const readable = {
    size: async () => BigInt((await file.stat()).size),
    read: async (offset, size) => {
      const buf = new Uint8Array(Number(size));
      await file.read(buf, 0, buf.length, Number(offset));
      return buf;
    },
  };
  return McapIndexedReader.Initialize({
    readable,
    decompressHandlers: { zstd: (buf, size) => fzstd.decompress(buf, new Uint8Array(Number(size))) },
  });
};
const reader = await openIndexed(process.argv[2]);
const expected = ["/camera/left", "/camera/right", "/stereo/disparity", "/cloud/obstacles", "/cloud/floor", "/map", "/can", "/log",
  "/plan/global", "/plan/local", "/tf", "/odom", "/cmd_vel", "/state", "/replay/cycle"];
const topics = new Map([...reader.channelsById.values()].map((c) => [c.id, c]));
const counts = new Map();
const firsts = new Map();
for await (const m of reader.readMessages()) {
  const t = topics.get(m.channelId).topic;
  counts.set(t, (counts.get(t) ?? 0) + 1);
  if (!firsts.has(t)) firsts.set(t, JSON.parse(new TextDecoder().decode(m.data)));
  if (t.startsWith("/camera/") || t === "/map") {
    const body = JSON.parse(new TextDecoder().decode(m.data));
    const bytes = Buffer.from(body.data, "base64").length;
    const want = t === "/map" ? body.column_count * (bytes / body.column_count) : body.step * body.height;
    if (bytes !== want || bytes === 0) fail(`${t}: ${bytes} data bytes`);
  }
}
console.log([...counts].map(([t, n]) => `${t} ${n}`).join(", "));
for (const t of expected) if (!counts.get(t)) fail(`no message on ${t}`);
const cam = summary.camera;
for (const t of ["/camera/left", "/camera/right", "/stereo/disparity"]) {
  const m = firsts.get(t);
  if (m.width !== cam.width || m.height !== cam.height) fail(`${t} is ${m.width}x${m.height}, camera ${cam.width}x${cam.height}`);
}
if (firsts.get("/camera/left").encoding !== "mono8" || firsts.get("/stereo/disparity").encoding !== "16UC1") fail("image encodings");
if (counts.get("/cmd_vel") !== summary.counters.setpoints) {
  fail(`/cmd_vel ${counts.get("/cmd_vel")} messages, summary.json setpoints ${summary.counters.setpoints}`);
}
const can = summary.counters.can_sent + summary.counters.can_received;
if (counts.get("/can") !== can) fail(`/can ${counts.get("/can")} frames, summary.json can_sent + can_received ${can}`);
if (summary.heap_allocations_after_init !== 0) fail(`heap allocations after init ${summary.heap_allocations_after_init}`);
if (summary.record.messages !== [...counts.values()].reduce((a, b) => a + b, 0)) fail("summary.json record.messages");
if (summary.record.dropped !== 0) fail(`summary.json record.dropped ${summary.record.dropped}`);
// Foxglove's schemas: the message has every required field and no other.
for (const ch of topics.values()) {
  const schema = reader.schemasById.get(ch.schemaId);
  if (!schema.name.startsWith("foxglove.")) continue;
  const official = foxglove[schema.name.slice("foxglove.".length)];
  if (!official) fail(`no Foxglove schema ${schema.name}`);
  if (!firsts.has(ch.topic)) continue;  // a channel this camera does not use (/camera/disparity_raw)
  const keys = Object.keys(firsts.get(ch.topic)).sort().join(",");
  const want = [...official.required].sort().join(",");
  if (keys !== want) fail(`${ch.topic} (${schema.name}) has ${keys}; Foxglove's schema requires ${want}`);
  if (schema.encoding !== "jsonschema" || ch.messageEncoding !== "json") fail(`${ch.topic} encodings`);
}
// The setup replay rebuilds the run from, found through the summary's metadata index.
const setup = [];
for await (const m of reader.readMetadata({ name: "stereonav.replay" })) setup.push(m);
if (setup.length !== 1) fail(`${setup.length} stereonav.replay metadata records`);
for (const k of ["board_yaml", "scenario_yaml", "period_ns", "camera_kind"]) {
  if (!setup[0].metadata.get(k)) fail(`stereonav.replay metadata has no ${k}`);
}
if (counts.get("/replay/cycle") !== summary.counters.cycles) fail(`/replay/cycle ${counts.get("/replay/cycle")}, cycles ${summary.counters.cycles}`);
if (process.argv[4]) {
  const replayed = await openIndexed(process.argv[4]);
  const cmdVel = async (r) => {
    const id = [...r.channelsById.values()].find((c) => c.topic === "/cmd_vel").id;
    const out = [];
    for await (const m of r.readMessages({ topics: ["/cmd_vel"] })) {
      if (m.channelId === id) out.push(`${m.logTime} ${new TextDecoder().decode(m.data)}`);
    }
    return out;
  };
  const a = await cmdVel(reader), b = await cmdVel(replayed);
  if (a.length !== b.length) fail(`/cmd_vel: ${a.length} recorded, ${b.length} replayed`);
  const i = a.findIndex((m, k) => m !== b[k]);
  if (i >= 0) fail(`/cmd_vel message ${i + 1} differs:\n  recorded ${a[i]}\n  replayed ${b[i]}`);
  if (a.length !== summary.counters.setpoints) fail("replayed /cmd_vel count");
  console.log(`ok: the replay's ${b.length} /cmd_vel messages equal the run's`);
}
console.log(`ok: ${expected.length} topics, images ${cam.width}x${cam.height}, ${counts.get("/cmd_vel")} /cmd_vel = setpoints`);
