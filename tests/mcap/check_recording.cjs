// Judges pkm's MCAP files with readers nobody in pkm wrote: @mcap/core (indexed reader with the
// summary and chunk CRCs, stream reader, Foxglove's CRC-32 for the data section) and
// @foxglove/omgidl-serialization or, for ros2msg schemas, @foxglove/rosmsg with
// @foxglove/rosmsg2-serialization (decode each sample with the schema stored in the file).
//
//   node check_recording.cjs verify FILE              exit 0 if valid; prints a summary line
//   node check_recording.cjs decode FILE TOPIC        one JSON line per sample of TOPIC
//   node check_recording.cjs schemas FILE             "topic encoding name" of each channel's schema
//   node check_recording.cjs span FILE TOPIC          seconds from TOPIC's first to last log_time
//   node check_recording.cjs count FILE [TOPIC]       number of samples (of TOPIC)
//   node check_recording.cjs compare FILE TOPIC ECHO  the recording's samples of TOPIC equal,
//        sample for sample, the `pkm echo TOPIC --json` lines in ECHO over the cycles both saw
//   node check_recording.cjs equal FILE TOPIC ECHO    ECHO holds exactly the file's samples
//   node check_recording.cjs foreign OUT              writes a valid MCAP file with a non-pkm
//        channel (written by @mcap/core), for pkm replay's bad-input case
// Modules are looked up in $PKM_NODE_MODULES (the test's npm ci, in the build tree).
"use strict";
const fs = require("fs");
const path = require("path");
const mod = (name) => require(path.join(process.env.PKM_NODE_MODULES, name));
const { McapIndexedReader, McapStreamReader, McapWriter, TempBuffer } = mod("@mcap/core");
const { parseIDL } = mod("@foxglove/omgidl-parser");
const { MessageReader } = mod("@foxglove/omgidl-serialization");
const { crc32 } = mod("@foxglove/crc");
const { parse: parseRosMsg } = mod("@foxglove/rosmsg");
const { MessageReader: Ros2MessageReader } = mod("@foxglove/rosmsg2-serialization");

function fail(msg) {
  console.error(`check_recording: ${msg}`);
  process.exit(1);
}

async function load(file) {
  const buf = fs.readFileSync(file);
  const readable = {
    size: async () => BigInt(buf.length),
    read: async (offset, n) => buf.subarray(Number(offset), Number(offset + n)),
  };
  const indexed = await McapIndexedReader.Initialize({ readable }); // summary CRC checked here
  const viaIndex = [];
  for await (const m of indexed.readMessages({ validateCrcs: true })) viaIndex.push(m);
  // The stream reader walks the file record by record (chunk CRCs checked).
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(buf);
  const viaStream = [];
  let dataEnd;
  const schemas = new Map();
  const channels = new Map();
  for (let r; (r = stream.nextRecord()); ) {
    if (r.type === "Message") viaStream.push(r);
    if (r.type === "Schema") schemas.set(r.id, r);
    if (r.type === "Channel") channels.set(r.id, r);
    if (r.type === "DataEnd") dataEnd = r;
  }
  if (!stream.done()) fail(`${file}: the stream reader did not reach the end of the file`);
  if (dataEnd === undefined) fail(`${file}: no DataEnd record`);
  // Data section CRC: every byte from the start of the file up to the DataEnd record.
  const crc = crc32(buf.subarray(0, Number(indexed.dataEndOffset)));
  if (dataEnd.dataSectionCrc !== 0 && dataEnd.dataSectionCrc !== crc) {
    fail(`${file}: data section CRC ${crc}, DataEnd says ${dataEnd.dataSectionCrc}`);
  }
  // The index finds every message the stream holds.
  const key = (m) => `${m.logTime}/${m.channelId}/${m.sequence}`;
  const a = viaIndex.map(key).sort();
  const b = viaStream.map(key).sort();
  if (a.length !== b.length || a.some((k, i) => k !== b[i])) {
    fail(`${file}: the index yields ${a.length} messages, the data section holds ${b.length}`);
  }
  const stats = indexed.statistics;
  if (stats === undefined || stats.messageCount !== BigInt(viaStream.length)) {
    fail(`${file}: statistics say ${stats && stats.messageCount} messages, the file holds ${viaStream.length}`);
  }
  return { indexed, messages: viaStream, schemas, channels, crc };
}

function plain(v) {
  if (typeof v === "bigint") return Number(v);
  if (ArrayBuffer.isView(v)) return Array.from(v, plain);
  if (Array.isArray(v)) return v.map(plain);
  if (v !== null && typeof v === "object") {
    const o = {};
    for (const k of Object.keys(v)) o[k] = plain(v[k]);
    return o;
  }
  return v;
}

// omgidl: @foxglove/omgidl-serialization with the IDL text; ros2msg (pkm record --ros2-names):
// @foxglove/rosmsg parses the .msg text (its dependencies after the "MSG: pkg/Type" lines) as
// ROS 2 does, @foxglove/rosmsg2-serialization reads the CDR as a ROS 2 message.
function decoder(rec, channelId) {
  const ch = rec.channels.get(channelId);
  const schema = rec.schemas.get(ch.schemaId);
  if (ch.messageEncoding !== "cdr") fail(`channel ${ch.topic}: message encoding ${ch.messageEncoding}`);
  const text = new TextDecoder().decode(schema.data);
  if (schema.encoding === "ros2msg") return new Ros2MessageReader(parseRosMsg(text, { ros2: true }));
  if (schema.encoding !== "omgidl") fail(`channel ${ch.topic}: schema encoding ${schema.encoding}`);
  return new MessageReader(schema.name, parseIDL(text));
}

function samplesOf(rec, topic) {
  const ids = [...rec.channels.values()]
    .filter((c) => c.topic === topic || c.metadata.get("pkm_topic") === topic)
    .map((c) => c.id);
  if (ids.length !== 1) fail(`${ids.length} channels for topic ${topic}`);
  const reader = decoder(rec, ids[0]);
  return rec.messages
    .filter((m) => m.channelId === ids[0])
    .map((m) => ({
      log_time: m.logTime,
      publish_time: m.publishTime,
      sample: plain(reader.readMessage(m.data)),
    }));
}

// pkm echo prints enums by name; the omgidl reader gives their values. Enum fields of the
// topics compared here: none in ee_state and drive_command.
function sameSample(rec, echo) {
  return JSON.stringify(rec) === JSON.stringify(echo);
}

function firstDifference(a, b, where = "") {
  if (typeof a !== typeof b) return `${where}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`;
  if (a !== null && typeof a === "object") {
    const keys = new Set([...Object.keys(a), ...Object.keys(b)]);
    for (const k of keys) {
      const d = firstDifference(a[k], b[k], `${where}.${k}`);
      if (d) return d;
    }
    return "";
  }
  return a === b ? "" : `${where}: ${JSON.stringify(a)} vs ${JSON.stringify(b)}`;
}

function readEcho(file) {
  return fs
    .readFileSync(file, "utf8")
    .split("\n")
    .filter((l) => l.length > 0)
    .map((l) => JSON.parse(l));
}

async function main() {
  const [cmd, file, topic, echoFile] = process.argv.slice(2);
  if (cmd === "foreign") {
    const buf = new TempBuffer();
    const w = new McapWriter({ writable: buf });
    await w.start({ profile: "", library: "not pkm" });
    const schema = await w.registerSchema({ name: "Point", encoding: "jsonschema", data: new TextEncoder().encode("{}") });
    const ch = await w.registerChannel({ topic: "/points", schemaId: schema, messageEncoding: "json", metadata: new Map() });
    for (let i = 0; i < 10; i++) {
      await w.addMessage({ channelId: ch, sequence: i, logTime: BigInt(i), publishTime: BigInt(i), data: new TextEncoder().encode("{}") });
    }
    await w.end();
    fs.writeFileSync(file, buf.get());
    return;
  }
  const rec = await load(file);
  if (cmd === "verify") {
    const topics = [...rec.channels.values()].map((c) => c.topic);
    // Every sample of every channel decodes with its stored schema.
    let decoded = 0;
    const readers = new Map();
    for (const m of rec.messages) {
      if (!readers.has(m.channelId)) readers.set(m.channelId, decoder(rec, m.channelId));
      readers.get(m.channelId).readMessage(m.data);
      ++decoded;
    }
    console.log(`${file}: valid MCAP (library '${rec.indexed.header.library}'), ${rec.messages.length} messages, ` +
      `${rec.indexed.chunkIndexes.length} chunks, data CRC ${rec.crc}, ${decoded} samples decoded; channels ${topics.join(" ")}`);
    return;
  }
  if (cmd === "schemas") {
    // One line per channel: topic, schema encoding, schema name.
    for (const c of rec.channels.values()) {
      const schema = rec.schemas.get(c.schemaId);
      console.log(`${c.topic} ${schema.encoding} ${schema.name}`);
    }
    return;
  }
  if (cmd === "span") {
    // Seconds between the first and the last log_time of TOPIC's samples.
    const r = samplesOf(rec, topic);
    console.log(Number(r[r.length - 1].log_time - r[0].log_time) * 1e-9);
    return;
  }
  if (cmd === "count") {
    console.log(topic === undefined ? rec.messages.length : samplesOf(rec, topic).length);
    return;
  }
  if (cmd === "decode") {
    for (const s of samplesOf(rec, topic)) console.log(JSON.stringify(s.sample));
    return;
  }
  const recorded = samplesOf(rec, topic);
  const echoed = readEcho(echoFile);
  if (cmd === "equal") {
    // Replayed through a best-effort writer into pkm echo's best-effort reader: a loaded machine
    // drops a few (seen in CI runs on 2 cores, another test on the other core: 1 of 2361, and
    // 43 of 2577). Every sample received must be the recorded one of its cycle, in order, and
    // at least 95 % of them must arrive.
    const byCycle = new Map(recorded.map((s) => [String(s.sample.stamp.cycle), s.sample]));
    let last = -1;
    for (const e of echoed) {
      const r = byCycle.get(String(e.stamp.cycle));
      if (r === undefined) fail(`${topic}: pkm echo got cycle ${e.stamp.cycle}, which the file does not hold`);
      if (Number(e.stamp.cycle) <= last) fail(`${topic}: cycle ${e.stamp.cycle} out of order`);
      last = Number(e.stamp.cycle);
      if (!sameSample(r, e)) fail(`${topic} cycle ${e.stamp.cycle}: ${firstDifference(r, e)}`);
    }
    if (echoed.length < 0.95 * recorded.length) fail(`${topic}: the file holds ${recorded.length} samples, pkm echo got ${echoed.length}`);
    console.log(`${topic}: pkm echo received ${echoed.length} of the ${recorded.length} recorded samples, each equal to the recorded one`);
    return;
  }
  if (cmd === "compare") {
    // The two subscribers joined at slightly different moments: compare over the cycles both
    // saw, and there they must be equal one by one. That span must hold nearly all of the
    // recording (the file under test), and most of what pkm echo got: which of the two matches
    // the stack's new writers first is a discovery race, and a CI run here saw the recorder
    // join 284 cycles (about 0.1 s of a lock-step run) after pkm echo, 17 % of a 1 s demo.
    if (echoed.length < 100) fail(`${topic}: pkm echo received only ${echoed.length} samples`);
    const cycle = (s) => s.stamp.cycle;
    const first = Math.max(cycle(recorded[0].sample), cycle(echoed[0]));
    const last = Math.min(cycle(recorded[recorded.length - 1].sample), cycle(echoed[echoed.length - 1]));
    const r = recorded.map((s) => s.sample).filter((s) => cycle(s) >= first && cycle(s) <= last);
    const e = echoed.filter((s) => cycle(s) >= first && cycle(s) <= last);
    if (r.length < 0.9 * recorded.length || e.length < 0.75 * echoed.length) {
      fail(`${topic}: only ${r.length} of ${recorded.length} recorded / ${echoed.length} echoed samples overlap`);
    }
    if (r.length !== e.length) fail(`${topic}: cycles ${first}..${last}: ${r.length} recorded, ${e.length} echoed samples`);
    for (let i = 0; i < r.length; ++i) {
      if (!sameSample(r[i], e[i])) fail(`${topic} cycle ${cycle(r[i])}: ${firstDifference(r[i], e[i])}`);
    }
    console.log(`${topic}: cycles ${first}..${last}: ${r.length} samples, recording = pkm echo one by one ` +
      `(recorded ${recorded.length}, echoed ${echoed.length})`);
    return;
  }
  fail(`unknown command ${cmd}`);
}

main().catch((e) => fail(e && e.message ? e.message : String(e)));
