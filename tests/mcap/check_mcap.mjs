// Reads a run.mcap written by mader-plots back with @mcap/core, the reference MCAP reader, and
// checks it against what the run should give (tests/integration/plots_run.sh):
//   node check_mcap.mjs FILE SCENE_MESSAGES T0 RATE_HZ STATIC_MESSAGES AGENTS
// Record by record (McapStreamReader): the header, the schema (foxglove.SceneUpdate,
// jsonschema, a JSON Schema with that title), the channels (/scene and /static_obstacles, json),
// the count of messages per channel, log times increasing and equal to the frame times
// T0 + k / RATE_HZ in ns, publish time = log time, every message a SceneUpdate whose entities
// carry the same time, one agent entity per agent with a cube; then through the summary
// (McapIndexedReader, which checks the footer's summary CRC): statistics and channels.
// Exits 1 with a message on the first failed check.
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const [file, sceneArg, t0Arg, rateArg, staticArg, agentsArg] = process.argv.slice(2);
if (!file || !sceneArg || !t0Arg || !rateArg || !staticArg || !agentsArg) {
  console.error("usage: node check_mcap.mjs FILE SCENE_MESSAGES T0 RATE_HZ STATIC_MESSAGES AGENTS");
  process.exit(2);
}
const expectScene = Number(sceneArg);
const t0 = Number(t0Arg);
const rate = Number(rateArg);
const expectStatic = Number(staticArg);
const agents = Number(agentsArg);

let failures = 0;
function check(ok, what) {
  if (!ok) {
    console.error(`check_mcap: FAILED: ${what}`);
    failures += 1;
    if (failures > 20) process.exit(1);
  }
}

const bytes = new Uint8Array(readFileSync(file));
const reader = new McapStreamReader({ validateCrcs: true });
reader.append(bytes);
const records = [];
for (let r; (r = reader.nextRecord()); ) records.push(r);
check(reader.done(), "the stream reader did not reach the end of the file");
check(records.length > 0 && records[0].type === "Header", "the first record is not a Header");
check(records.at(-1)?.type === "Footer", "the last record is not a Footer");

const schemas = records.filter((r) => r.type === "Schema");
const channels = new Map();
for (const r of records) if (r.type === "Channel") channels.set(r.id, r);
check(schemas.length >= 1, "no Schema record");
const schema = schemas[0];
check(schema?.name === "foxglove.SceneUpdate", `schema name ${schema?.name}`);
check(schema?.encoding === "jsonschema", `schema encoding ${schema?.encoding}`);
let schemaJson = {};
try {
  schemaJson = JSON.parse(new TextDecoder().decode(schema.data));
} catch (e) {
  check(false, `the schema is not JSON: ${e}`);
}
check(schemaJson.title === "foxglove.SceneUpdate", "the JSON Schema's title");
check(
  schemaJson.properties?.entities?.items?.properties?.cubes !== undefined,
  "the JSON Schema has no entities[].cubes",
);

const byTopic = (topic) => [...channels.values()].find((c) => c.topic === topic);
const scene = byTopic("/scene");
const statics = byTopic("/static_obstacles");
check(scene !== undefined, "no /scene channel");
check(statics !== undefined, "no /static_obstacles channel");
for (const c of [scene, statics]) {
  if (!c) continue;
  check(c.messageEncoding === "json", `${c.topic}: message encoding ${c.messageEncoding}`);
  check(c.schemaId === schema.id, `${c.topic}: schema id ${c.schemaId}`);
}

const messages = records.filter((r) => r.type === "Message");
const sceneMessages = messages.filter((m) => m.channelId === scene?.id);
const staticMessages = messages.filter((m) => m.channelId === statics?.id);
check(sceneMessages.length === expectScene,
  `/scene: ${sceneMessages.length} messages, expected ${expectScene}`);
check(staticMessages.length === expectStatic,
  `/static_obstacles: ${staticMessages.length} messages, expected ${expectStatic}`);

const decoder = new TextDecoder();
let last = -1n;
sceneMessages.forEach((m, k) => {
  const expected = BigInt(Math.round((t0 + k / rate) * 1e9));
  const diff = m.logTime > expected ? m.logTime - expected : expected - m.logTime;
  check(diff <= 1n, `/scene message ${k}: log time ${m.logTime} ns, expected ${expected}`);
  check(m.logTime > last, `/scene message ${k}: log time ${m.logTime} not increasing`);
  check(m.publishTime === m.logTime, `/scene message ${k}: publish time differs`);
  last = m.logTime;
  let u;
  try {
    u = JSON.parse(decoder.decode(m.data));
  } catch (e) {
    check(false, `/scene message ${k} is not JSON: ${e}`);
    return;
  }
  check(Array.isArray(u.entities) && Array.isArray(u.deletions), `/scene message ${k}: not a SceneUpdate`);
  const agentEntities = u.entities.filter((e) => e.id.startsWith("agent/"));
  check(agentEntities.length === agents, `/scene message ${k}: ${agentEntities.length} agents`);
  for (const e of u.entities) {
    const ns = BigInt(e.timestamp.sec) * 1000000000n + BigInt(e.timestamp.nsec);
    check(ns === m.logTime, `/scene message ${k}: entity ${e.id} stamped ${ns}`);
    check(e.frame_id === "world", `entity ${e.id}: frame ${e.frame_id}`);
    check(e.cubes.length === 1, `entity ${e.id}: ${e.cubes.length} cubes`);
    const c = e.cubes[0];
    check(c.size.x > 0 && c.size.y > 0 && c.size.z > 0, `entity ${e.id}: cube size`);
    check(c.pose.orientation.w === 1, `entity ${e.id}: orientation`);
  }
});

// Through the summary section.
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const indexed = await McapIndexedReader.Initialize({ readable });
const stats = indexed.statistics;
check(stats !== undefined, "no Statistics record in the summary");
if (stats) {
  check(stats.messageCount === BigInt(expectScene + expectStatic),
    `statistics: ${stats.messageCount} messages`);
  check(stats.channelMessageCounts.get(scene?.id) === BigInt(expectScene),
    "statistics: /scene count");
  check(stats.messageStartTime === sceneMessages[0]?.logTime, "statistics: start time");
  check(stats.messageEndTime === sceneMessages.at(-1)?.logTime, "statistics: end time");
  check(stats.schemaCount === 1 && stats.channelCount === 2, "statistics: schema and channel counts");
}
check(indexed.channelsById.get(scene?.id)?.topic === "/scene", "summary: /scene channel");
check(indexed.schemasById.get(schema.id)?.name === "foxglove.SceneUpdate", "summary: schema");
check(indexed.footer.summaryCrc !== 0, "the footer has no summary CRC");

if (failures > 0) process.exit(1);
console.log(
  `check_mcap: ${file}: ${sceneMessages.length} /scene and ${staticMessages.length} ` +
    `/static_obstacles messages, t = ${Number(sceneMessages[0].logTime) / 1e9}..` +
    `${Number(sceneMessages.at(-1).logTime) / 1e9} s: ok`,
);
