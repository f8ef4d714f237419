// Reads an MCAP file of `afeis record` with readers no one here wrote:
// @mcap/core's indexed reader (footer, summary, chunk indexes, message
// indexes, the summary CRC) and its stream reader (every record from the
// start, every chunk CRC), decompressing zstd with fzstd and LZ4 frames with
// lz4js; then decodes every message with @foxglove/omgidl-serialization from
// the schema text in the file alone, and compares with what the C++ test
// published (tests/integration/recording_test.cpp).
//
//   node read_mcap.mjs FILE [EXPECTED.json]
//
// EXPECTED.json: [{"topic": T, "fields": {...}}, ...] in publication order
// per topic; each entry is matched against that topic's next message in
// the file: every field it names must be equal (nested objects and arrays
// field by field; numbers within float precision; integers written as
// strings compared with 64-bit ones exactly). Prints one JSON line:
// {"ok":true,"messages":N,"topics":{T:count},"compression":[...]}, or
// {"ok":false,"error":...} and exits 1.
import { readFile } from "node:fs/promises";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const decompressHandlers = {
  zstd: (buffer, size) => zstdDecompress(buffer, new Uint8Array(Number(size))),
  lz4: (buffer, size) => Uint8Array.from(lz4.decompress(buffer, Number(size))),
};

function fail(message) {
  console.log(JSON.stringify({ ok: false, error: message }));
  process.exit(1);
}

// A decoded value as JSON can say it (bigint as a string, bytes as an array).
function plain(v) {
  if (typeof v === "bigint") return v.toString();
  if (v instanceof Uint8Array || ArrayBuffer.isView(v)) return Array.from(v);
  if (Array.isArray(v)) return v.map(plain);
  if (v && typeof v === "object") return Object.fromEntries(Object.entries(v).map(([k, x]) => [k, plain(x)]));
  return v;
}

// Where `got` differs from `want` (which may name only some fields), or null.
function differs(want, got, path) {
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) return `${path}: ${JSON.stringify(got)} is not ${JSON.stringify(want)}`;
    for (let i = 0; i < want.length; i++) {
      const d = differs(want[i], got[i], `${path}[${i}]`);
      if (d) return d;
    }
    return null;
  }
  if (want && typeof want === "object") {
    if (!got || typeof got !== "object") return `${path}: ${JSON.stringify(got)} is not an object`;
    for (const k of Object.keys(want)) {
      if (!(k in got)) return `${path}.${k}: missing (decoded: ${Object.keys(got).join(", ")})`;
      const d = differs(want[k], got[k], `${path}.${k}`);
      if (d) return d;
    }
    return null;
  }
  if (typeof want === "number" && typeof got === "number") {
    return Math.abs(want - got) <= 1e-6 * Math.max(1, Math.abs(want)) ? null : `${path}: ${got} is not ${want}`;
  }
  return String(want) === String(got) ? null : `${path}: ${JSON.stringify(got)} is not ${JSON.stringify(want)}`;
}

const [file, expectedFile] = process.argv.slice(2);
if (!file) fail("usage: node read_mcap.mjs FILE [EXPECTED.json]");
const bytes = new Uint8Array(await readFile(file));

// 1. Indexed: through the footer and the summary.
let indexed;
try {
  indexed = await McapIndexedReader.Initialize({
    readable: {
      size: async () => BigInt(bytes.length),
      read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
    },
    decompressHandlers,
  });
} catch (e) {
  fail(`McapIndexedReader: ${e.message}`);
}
const decoders = new Map();
for (const [id, channel] of indexed.channelsById) {
  const schema = indexed.schemasById.get(channel.schemaId);
  if (!schema) fail(`channel ${channel.topic}: no schema ${channel.schemaId} in the summary`);
  if (schema.encoding !== "omgidl") fail(`schema ${schema.name}: encoding ${schema.encoding}`);
  if (channel.messageEncoding !== "cdr") fail(`channel ${channel.topic}: message encoding ${channel.messageEncoding}`);
  if (!channel.metadata.get("qos_profile")) fail(`channel ${channel.topic}: no qos_profile in its metadata`);
  let definitions;
  try {
    definitions = parseIDL(new TextDecoder().decode(schema.data));
  } catch (e) {
    fail(`schema ${schema.name}: parseIDL: ${e.message}`);
  }
  decoders.set(id, { topic: channel.topic, reader: new MessageReader(schema.name, definitions) });
}
const byTopic = new Map();
const indexedKeys = [];
let count = 0;
for await (const m of indexed.readMessages()) {
  const d = decoders.get(m.channelId);
  let decoded;
  try {
    decoded = plain(d.reader.readMessage(m.data));
  } catch (e) {
    fail(`${d.topic} message ${m.sequence}: ${e.message}`);
  }
  if (!byTopic.has(d.topic)) byTopic.set(d.topic, []);
  byTopic.get(d.topic).push(decoded);
  indexedKeys.push(`${m.channelId}/${m.sequence}/${m.logTime}`);
  count++;
}
const stats = indexed.statistics;
if (!stats || stats.messageCount !== BigInt(count)) fail(`Statistics says ${stats?.messageCount} messages, the index ${count}`);

// 2. Streamed: every record from the start, each chunk's CRC checked.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(bytes);
const streamKeys = [];
const compression = new Set();
for (let r; (r = stream.nextRecord()); ) {
  if (r.type === "Message") streamKeys.push(`${r.channelId}/${r.sequence}/${r.logTime}`);
}
if (!stream.done()) fail("McapStreamReader: the file does not end with its footer and magic");
for (const ci of indexed.chunkIndexes) compression.add(ci.compression);
// The index orders by log time; the stream is file order: the same set.
if (JSON.stringify([...streamKeys].sort()) !== JSON.stringify([...indexedKeys].sort())) {
  fail(`the stream reader read ${streamKeys.length} messages, the indexed reader ${indexedKeys.length}`);
}

// 3. What the C++ test published.
if (expectedFile) {
  const expected = JSON.parse(await readFile(expectedFile, "utf8"));
  const next = new Map();
  for (const e of expected) {
    const got = byTopic.get(e.topic) ?? [];
    const i = next.get(e.topic) ?? 0;
    if (i >= got.length) fail(`${e.topic}: ${got.length} messages, expected at least ${i + 1}`);
    const d = differs(e.fields, got[i], `${e.topic}[${i}]`);
    if (d) fail(d);
    next.set(e.topic, i + 1);
  }
}
console.log(JSON.stringify({
  ok: true,
  messages: count,
  topics: Object.fromEntries([...byTopic].map(([t, ms]) => [t, ms.length])),
  compression: [...compression],
}));
