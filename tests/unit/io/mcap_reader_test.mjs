// Reads an MCAP file written by stereonav with the @mcap/core npm package's indexed reader (the
// library Foxglove's tools read with): summary, statistics, channels, and every message through
// the chunk and message indexes with CRCs checked. Expects mcap_sample's content.
//   node mcap_reader_test.mjs FILE.mcap   (NODE_PATH: where @mcap/core and fzstd are installed)
import { open } from "node:fs/promises";
import { createRequire } from "node:module";
import path from "node:path";

const require = createRequire(path.join(process.env.NODE_PATH ?? ".", "x.js"));
const { McapIndexedReader } = require("@mcap/core");
const fzstd = require("fzstd");

const fail = (why) => {
  console.error(`FAIL: ${why}`);
  process.exit(1);
};

const file = await open(process.argv[2], "r");
const readable = {
  size: async () => BigInt((await file.stat()).size),
  read: async (offset, size) => {
    const buf = new Uint8Array(Number(size));
    const { bytesRead } = await file.read(buf, 0, buf.length, Number(offset));
    if (bytesRead !== buf.length) throw new Error("short read");
    return buf;
  },
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (buf, size) => fzstd.decompress(buf, new Uint8Array(Number(size))) },
});
const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
console.log(`library "${reader.header.library}", ${reader.chunkIndexes.length} chunks, topics ${topics.join(" ")}`);
if (topics.join(",") !== "/sample/a,/sample/b,/sample/c") fail(`topics ${topics}`);
if (reader.statistics?.messageCount !== 300n) fail(`statistics.messageCount ${reader.statistics?.messageCount}`);
if (reader.chunkIndexes.length < 5) fail("expected several chunks");
let n = 0;
let last = -1n;
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const body = JSON.parse(new TextDecoder().decode(m.data));
  const topic = reader.channelsById.get(m.channelId).topic;
  if (body.i !== n) fail(`message ${n} holds i=${body.i}`);
  if (topic !== `/sample/${"abc"[n % 3]}`) fail(`message ${n} on ${topic}`);
  if (m.logTime !== 1000000000n + BigInt(n) * 1000000n || m.logTime <= last) fail(`message ${n} log time ${m.logTime}`);
  last = m.logTime;
  ++n;
}
if (n !== 300) fail(`read ${n} messages`);
let b = 0;
for await (const m of reader.readMessages({ topics: ["/sample/b"], startTime: 1100000000n })) {
  if (m.logTime < 1100000000n) fail("time filter");
  ++b;
}
if (b !== 67) fail(`/sample/b from 1.1 s: ${b} messages`);  // i = 100..299 with i % 3 == 1
console.log(`read ${n} messages in order through the indexes (CRCs checked); /sample/b from 1.1 s: ${b}`);
