// usage: node check_mcap.mjs FILE.mcap EXPECTED.json
//
// Verifies an MCAP file written by cairn with the reference TypeScript implementation (@mcap/core):
//  - McapStreamReader: every record in file order, chunks decompressed and CRC-checked, messages equal
//    to the manifest (topic, sequence, log/publish time, size, sha256 of the payload), chunk records
//    consistent with the summary's chunk indexes, DataEnd data-section CRC recomputed.
//  - McapIndexedReader over a file handle: footer, summary CRC, statistics, channels, schemas,
//    metadata, summary offsets, and readMessages() through the chunk + message indexes in log-time
//    order, again equal to the manifest.
// Exits 1 with every mismatch listed, 0 with one summary line.

import { createHash } from "node:crypto";
import { open, readFile } from "node:fs/promises";
import zlib from "node:zlib";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress as zstdDecompress } from "fzstd";
import lz4 from "lz4js";

const [file, manifestPath] = process.argv.slice(2);
if (!file || !manifestPath) {
  console.error("usage: node check_mcap.mjs FILE.mcap EXPECTED.json");
  process.exit(2);
}

const errors = [];
function check(condition, message) {
  if (!condition) errors.push(message);
  return condition;
}
function fail(message) {
  errors.push(message);
}
const MAX_ERRORS_SHOWN = 40;

const decompressHandlers = {
  zstd: (buffer, size) => {
    const out = zstdDecompress(buffer, new Uint8Array(Number(size)));
    if (out.byteLength !== Number(size)) throw new Error(`zstd chunk decompressed to ${out.byteLength}, expected ${size}`);
    return out;
  },
  lz4: (buffer, size) => {
    const out = new Uint8Array(Number(size));
    const n = lz4.decompressFrame(buffer, out);
    if (n !== Number(size)) throw new Error(`lz4 chunk decompressed to ${n}, expected ${size}`);
    return out;
  },
};

// CRC-32 (IEEE): node:zlib's when present (Node >= 20.15), else a plain table implementation.
const crcTable = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) {
    let c = n;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    t[n] = c >>> 0;
  }
  return t;
})();
function crc32(bytes) {
  if (typeof zlib.crc32 === "function") return zlib.crc32(bytes) >>> 0;
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = crcTable[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const sha256 = (bytes) => createHash("sha256").update(bytes).digest("hex");
const mapToObject = (m) => Object.fromEntries([...m.entries()].map(([k, v]) => [String(k), v]));
// JSON with object keys sorted, so that key order (nlohmann sorts, JS keeps insertion) does not matter.
const canonical = (v) =>
  Array.isArray(v) ? v.map(canonical)
  : v !== null && typeof v === "object" ? Object.fromEntries(Object.keys(v).sort().map((k) => [k, canonical(v[k])]))
  : v;
const sameJson = (a, b) => JSON.stringify(canonical(a)) === JSON.stringify(canonical(b));

function compareMessage(where, got, topicOf, want) {
  const prefix = `${where}: message channel ${want.channel} seq ${want.sequence}`;
  check(got.channelId === want.channel, `${prefix}: channel id ${got.channelId} != ${want.channel}`);
  check(topicOf(got.channelId) === want.topic, `${prefix}: topic ${topicOf(got.channelId)} != ${want.topic}`);
  check(got.sequence === want.sequence, `${prefix}: sequence ${got.sequence} != ${want.sequence}`);
  check(got.logTime === BigInt(want.log_time), `${prefix}: log_time ${got.logTime} != ${want.log_time}`);
  check(got.publishTime === BigInt(want.publish_time), `${prefix}: publish_time ${got.publishTime} != ${want.publish_time}`);
  check(got.data.byteLength === want.size, `${prefix}: size ${got.data.byteLength} != ${want.size}`);
  check(sha256(got.data) === want.sha256, `${prefix}: payload sha256 differs`);
}

const manifest = JSON.parse(await readFile(manifestPath, "utf8"));
const bytes = new Uint8Array(await readFile(file));
check(bytes.byteLength === manifest.file_size, `file size ${bytes.byteLength} != writer's ${manifest.file_size}`);

// ---- stream reader: file order --------------------------------------------------------------------
const stream = { messages: [], chunks: [], channels: new Map(), schemas: new Map(), metadata: [], dataEnd: undefined };
try {
  const reader = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  reader.append(bytes);
  let record;
  let currentChunk;
  while ((record = reader.nextRecord())) {
    switch (record.type) {
      case "Header":
        check(record.profile === manifest.profile, `header profile ${record.profile} != ${manifest.profile}`);
        check(record.library === manifest.library, `header library ${record.library} != ${manifest.library}`);
        break;
      case "Schema":
        stream.schemas.set(record.id, record);
        break;
      case "Channel":
        stream.channels.set(record.id, record);
        break;
      case "Chunk":
        currentChunk = { record, minTime: undefined, maxTime: undefined, messages: 0 };
        stream.chunks.push(currentChunk);
        check(record.uncompressedCrc !== 0, `chunk ${stream.chunks.length - 1} has no CRC`);
        check(record.compression === manifest.compression,
          `chunk ${stream.chunks.length - 1} compression '${record.compression}' != '${manifest.compression}'`);
        break;
      case "Message":
        stream.messages.push(record);
        if (currentChunk) {
          currentChunk.messages++;
          if (currentChunk.minTime === undefined || record.logTime < currentChunk.minTime) currentChunk.minTime = record.logTime;
          if (currentChunk.maxTime === undefined || record.logTime > currentChunk.maxTime) currentChunk.maxTime = record.logTime;
        }
        break;
      case "MessageIndex":
        currentChunk = undefined;
        break;
      case "Metadata":
        stream.metadata.push(record);
        break;
      case "DataEnd":
        stream.dataEnd = record;
        currentChunk = undefined;
        break;
      default:
        break;
    }
  }
  check(reader.done(), "stream reader did not reach the end of the file (footer + magic)");
} catch (error) {
  fail(`stream reader: ${error.message}`);
}

check(stream.messages.length === manifest.messages.length,
  `stream reader: ${stream.messages.length} messages, manifest has ${manifest.messages.length}`);
const streamTopic = (id) => stream.channels.get(id)?.topic;
for (let i = 0; i < Math.min(stream.messages.length, manifest.messages.length); i++) {
  compareMessage(`stream[${i}]`, stream.messages[i], streamTopic, manifest.messages[i]);
}
check(stream.chunks.length === manifest.statistics.chunk_count,
  `stream reader: ${stream.chunks.length} chunks, writer wrote ${manifest.statistics.chunk_count}`);
check(stream.dataEnd !== undefined, "stream reader: no DataEnd record");

// ---- indexed reader: summary + index ---------------------------------------------------------------
const handle = await open(file, "r");
try {
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, length) => {
      const buffer = new Uint8Array(Number(length));
      const { bytesRead } = await handle.read(buffer, 0, Number(length), Number(offset));
      if (bytesRead !== Number(length)) throw new Error(`short read at ${offset}: ${bytesRead} of ${length}`);
      return buffer;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
  check(reader.footer.summaryCrc !== 0, "footer summary CRC is 0 (not computed)");

  // Data-section CRC: every byte before DataEnd, recomputed here.
  check(reader.dataSectionCrc !== undefined, "DataEnd carries no data-section CRC");
  if (reader.dataSectionCrc !== undefined) {
    const computed = crc32(bytes.subarray(0, Number(reader.dataEndOffset)));
    check(computed === reader.dataSectionCrc, `data-section CRC ${reader.dataSectionCrc} != computed ${computed}`);
  }

  // Channels and schemas.
  check(reader.channelsById.size === manifest.channels.length,
    `summary has ${reader.channelsById.size} channels, manifest ${manifest.channels.length}`);
  for (const want of manifest.channels) {
    const got = reader.channelsById.get(want.id);
    if (!check(got !== undefined, `summary lacks channel ${want.id}`)) continue;
    check(got.topic === want.topic, `channel ${want.id} topic ${got.topic} != ${want.topic}`);
    check(got.messageEncoding === want.message_encoding, `channel ${want.id} encoding ${got.messageEncoding}`);
    check(got.schemaId === want.schema_id, `channel ${want.id} schema ${got.schemaId} != ${want.schema_id}`);
    check(sameJson(mapToObject(got.metadata), want.metadata), `channel ${want.id} metadata differs`);
    const inData = stream.channels.get(want.id);
    check(inData !== undefined && inData.topic === got.topic && inData.schemaId === got.schemaId &&
      inData.messageEncoding === got.messageEncoding && sameJson(mapToObject(inData.metadata), mapToObject(got.metadata)),
      `channel ${want.id}: data-section record differs from summary`);
  }
  check(reader.schemasById.size === manifest.schemas.length, `summary has ${reader.schemasById.size} schemas`);
  for (const want of manifest.schemas) {
    const got = reader.schemasById.get(want.id);
    if (!check(got !== undefined, `summary lacks schema ${want.id}`)) continue;
    check(got.name === want.name && got.encoding === want.encoding, `schema ${want.id} name/encoding differ`);
    check(sha256(got.data) === want.sha256, `schema ${want.id} data differs`);
  }

  // Statistics.
  const s = reader.statistics;
  const ws = manifest.statistics;
  if (check(s !== undefined, "summary has no Statistics record")) {
    check(s.messageCount === BigInt(ws.message_count), `statistics message_count ${s.messageCount} != ${ws.message_count}`);
    check(s.chunkCount === ws.chunk_count, `statistics chunk_count ${s.chunkCount} != ${ws.chunk_count}`);
    check(s.schemaCount === ws.schema_count, `statistics schema_count ${s.schemaCount} != ${ws.schema_count}`);
    check(s.channelCount === ws.channel_count, `statistics channel_count ${s.channelCount} != ${ws.channel_count}`);
    check(s.metadataCount === ws.metadata_count, `statistics metadata_count ${s.metadataCount} != ${ws.metadata_count}`);
    check(s.attachmentCount === 0, `statistics attachment_count ${s.attachmentCount}`);
    check(s.messageStartTime === BigInt(ws.message_start_time), `statistics start ${s.messageStartTime} != ${ws.message_start_time}`);
    check(s.messageEndTime === BigInt(ws.message_end_time), `statistics end ${s.messageEndTime} != ${ws.message_end_time}`);
    const counts = Object.fromEntries([...s.channelMessageCounts.entries()].map(([k, v]) => [String(k), Number(v)]));
    check(sameJson(Object.keys(counts).sort().map((k) => [k, counts[k]]),
      Object.keys(ws.channel_message_counts).sort().map((k) => [k, ws.channel_message_counts[k]])),
      `statistics channel_message_counts ${JSON.stringify(counts)} != ${JSON.stringify(ws.channel_message_counts)}`);
  }

  // Chunk indexes agree with the chunk records the stream reader saw, in file order.
  const chunkIndexes = [...reader.chunkIndexes].sort((a, b) => (a.chunkStartOffset < b.chunkStartOffset ? -1 : 1));
  check(chunkIndexes.length === stream.chunks.length,
    `summary has ${chunkIndexes.length} chunk indexes, stream saw ${stream.chunks.length} chunks`);
  let indexedMessageTotal = 0;
  for (let i = 0; i < Math.min(chunkIndexes.length, stream.chunks.length); i++) {
    const ci = chunkIndexes[i];
    const chunk = stream.chunks[i];
    const at = `chunk index ${i} (offset ${ci.chunkStartOffset})`;
    check(ci.messageStartTime === chunk.record.messageStartTime && ci.messageStartTime === chunk.minTime,
      `${at}: start time ${ci.messageStartTime}, chunk says ${chunk.record.messageStartTime}, messages min ${chunk.minTime}`);
    check(ci.messageEndTime === chunk.record.messageEndTime && ci.messageEndTime === chunk.maxTime,
      `${at}: end time ${ci.messageEndTime}, chunk says ${chunk.record.messageEndTime}, messages max ${chunk.maxTime}`);
    check(ci.uncompressedSize === chunk.record.uncompressedSize, `${at}: uncompressed size differs from chunk record`);
    check(ci.compressedSize === BigInt(chunk.record.records.byteLength), `${at}: compressed size differs from chunk record`);
    check(ci.compression === chunk.record.compression, `${at}: compression differs from chunk record`);
    check(ci.messageIndexOffsets.size > 0, `${at}: no message index offsets`);
    if (i + 1 < chunkIndexes.length) {
      check(ci.chunkStartOffset + ci.chunkLength + ci.messageIndexLength === chunkIndexes[i + 1].chunkStartOffset ||
        ci.chunkStartOffset + ci.chunkLength + ci.messageIndexLength < chunkIndexes[i + 1].chunkStartOffset,
        `${at}: chunk + message indexes overlap the next chunk`);
    }
    indexedMessageTotal += chunk.messages;
  }
  check(indexedMessageTotal === manifest.messages.length, `chunks hold ${indexedMessageTotal} messages`);

  // Summary offsets for every non-empty group cairn writes (the spec lets a writer omit empty groups).
  const groups = [[0x03, "schema", manifest.schemas.length], [0x04, "channel", manifest.channels.length],
    [0x0b, "statistics", 1], [0x08, "chunk index", manifest.statistics.chunk_count],
    [0x0d, "metadata index", manifest.metadata.length]];
  for (const [opcode, name, entries] of groups) {
    if (entries === 0) continue;
    check(reader.summaryOffsetsByOpcode.has(opcode), `no summary offset for the ${name} group`);
  }

  // Metadata through the metadata indexes.
  const metadata = [];
  for await (const m of reader.readMetadata()) metadata.push({ name: m.name, entries: mapToObject(m.metadata) });
  check(sameJson(metadata, manifest.metadata), `metadata ${JSON.stringify(metadata)} != ${JSON.stringify(manifest.metadata)}`);
  check(sameJson(stream.metadata.map((m) => ({ name: m.name, entries: mapToObject(m.metadata) })), manifest.metadata),
    "data-section metadata records differ from the manifest");

  // Messages through the index: log-time order, same set as the manifest.
  const expectedByKey = new Map(manifest.messages.map((m) => [`${m.channel}/${m.sequence}`, m]));
  const indexedTopic = (id) => reader.channelsById.get(id)?.topic;
  let count = 0;
  let previousTime;
  const seen = new Set();
  for await (const message of reader.readMessages()) {
    const key = `${message.channelId}/${message.sequence}`;
    const want = expectedByKey.get(key);
    if (!check(want !== undefined, `indexed read: unexpected message ${key}`)) continue;
    check(!seen.has(key), `indexed read: message ${key} twice`);
    seen.add(key);
    compareMessage(`indexed[${count}]`, message, indexedTopic, want);
    check(previousTime === undefined || message.logTime >= previousTime,
      `indexed read: log time went back from ${previousTime} to ${message.logTime} at ${count}`);
    previousTime = message.logTime;
    count++;
    if (errors.length > MAX_ERRORS_SHOWN) break;
  }
  check(count === manifest.messages.length, `indexed read: ${count} messages, manifest has ${manifest.messages.length}`);

  // Per-topic reads use the message indexes of that channel only.
  for (const want of manifest.channels) {
    let n = 0;
    for await (const message of reader.readMessages({ topics: [want.topic] })) {
      check(message.channelId === want.id, `topic read ${want.topic}: got channel ${message.channelId}`);
      n++;
    }
    const expected = manifest.statistics.channel_message_counts[String(want.id)];
    check(n === expected, `topic read ${want.topic}: ${n} messages, expected ${expected}`);
  }
} catch (error) {
  fail(`indexed reader: ${error.message}`);
} finally {
  await handle.close();
}

if (errors.length > 0) {
  console.error(`check_mcap: ${file}: ${errors.length} problem(s):`);
  for (const e of errors.slice(0, MAX_ERRORS_SHOWN)) console.error(`  - ${e}`);
  if (errors.length > MAX_ERRORS_SHOWN) console.error(`  ... and ${errors.length - MAX_ERRORS_SHOWN} more`);
  process.exit(1);
}
console.log(`check_mcap: OK ${file}: ${manifest.messages.length} messages, ${manifest.statistics.chunk_count} chunks, ` +
  `compression '${manifest.compression}', stream + indexed readers agree with the manifest`);
