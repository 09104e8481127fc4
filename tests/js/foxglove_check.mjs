// Reads vbi recordings the way Foxglove (and Lichtblick) do: @mcap/core's
// indexed reader, protobufjs types built from each channel's embedded
// FileDescriptorSet (Root.fromDescriptor), messages decoded with
// toObject({ defaults: true }). Then checks what a user of the 3-D and Plot
// panels depends on:
//
// - every message of every channel decodes;
// - a seek (Foxglove's backfill: the last message at or before the seek time
//   of each topic) places every vehicle in the transform tree;
// - in a replay, each run's frames live in its own namespace
//   (runs/<name>/...), every run's bridge hangs from `world`, every run keeps
//   its config.toml attachment;
// - every path plotted by the shipped layouts resolves to a number, and the
//   probe path the README documents resolves to the probe's displacement.
//
// Usage: node foxglove_check.mjs DIR REPO
//   DIR holds run.mcap (two vehicles, one driving towards -x), replay.mcap
//   (a replay of runs named a and b) and probes.mcap (a run with named
//   probes); REPO is the repository root (for configs/foxglove-*.json).
// Prints one "ok ..." line per check; exits 1 on the first failure.

import { McapIndexedReader } from "@mcap/core";
import protobufjs from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { decompress } from "fzstd";
import fs from "node:fs/promises";
import path from "node:path";

const [dir, repo] = process.argv.slice(2);
if (!dir || !repo) {
  console.error("usage: node foxglove_check.mjs DIR REPO");
  process.exit(2);
}

function fail(what) {
  console.error(`FAIL ${what}`);
  process.exit(1);
}

function check(cond, what) {
  if (!cond) fail(what);
  console.log(`ok ${what}`);
}

async function open(file) {
  const handle = await fs.open(file, "r");
  const size = (await handle.stat()).size;
  const readable = {
    size: async () => BigInt(size),
    read: async (offset, length) => {
      const buf = new Uint8Array(Number(length));
      await handle.read(buf, 0, Number(length), Number(offset));
      return buf;
    },
  };
  const reader = await McapIndexedReader.Initialize({
    readable,
    decompressHandlers: { zstd: (data) => decompress(data) },
  });
  // Foxglove: one protobufjs type per channel, from the schema's descriptors.
  const types = new Map();
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    if (!schema || schema.encoding !== "protobuf") continue;
    const set = descriptor.FileDescriptorSet.decode(schema.data);
    const root = protobufjs.Root.fromDescriptor(set);
    root.resolveAll();
    types.set(id, { type: root.lookupType(schema.name), schema: schema.name, topic: ch.topic });
  }
  const decode = (m) => {
    const t = types.get(m.channelId);
    return t.type.toObject(t.type.decode(m.data), { defaults: true });
  };
  const topicOf = new Map([...reader.channelsById].map(([id, ch]) => [ch.topic, id]));
  return { reader, types, decode, topicOf, file };
}

async function decodeAll(rec) {
  let n = 0;
  let errors = 0;
  for await (const m of rec.reader.readMessages()) {
    try {
      rec.decode(m);
    } catch (e) {
      errors += 1;
      if (errors === 1) console.error(`${rec.file}: ${e}`);
    }
    n += 1;
  }
  check(errors === 0 && n > 0, `${path.basename(rec.file)}: ${n} messages decoded, ${errors} errors`);
}

// Foxglove's backfill on seek: per topic, the last message at or before t.
async function backfill(rec, topic, t) {
  for await (const m of rec.reader.readMessages({ topics: [topic], endTime: t, reverse: true })) {
    return rec.decode(m);
  }
  return undefined;
}

function transformsOf(msg) {
  return msg.transforms ?? [msg];
}

function midTime(rec) {
  const s = rec.reader.statistics;
  return (s.messageStartTime + s.messageEndTime) / 2n;
}

// The value a Foxglove message path picks: `a.b[3].c` and `m[:]{key=="x"}.value.c`.
function pick(msg, field) {
  let v = msg;
  const re = /([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]|\[:\]\{(\w+)=="([^"]*)"\}/g;
  let m;
  while ((m = re.exec(field))) {
    if (v === undefined) return undefined;
    if (m[1] !== undefined) v = v[m[1]];
    else if (m[2] !== undefined) v = v[Number(m[2])];
    else v = (v.find ? v.find((e) => String(e[m[3]]) === m[4]) : undefined);
  }
  return v;
}

async function plotted(rec, layoutFile) {
  const layout = JSON.parse(await fs.readFile(layoutFile, "utf8"));
  const t = midTime(rec);
  let n = 0;
  for (const [id, panel] of Object.entries(layout.configById)) {
    if ("title" in panel) fail(`${id}: "title" is ignored by Foxglove, use foxglovePanelTitle`);
    check(typeof panel.foxglovePanelTitle === "string", `${id} titled "${panel.foxglovePanelTitle}"`);
    for (const p of panel.paths ?? []) {
      const dot = p.value.indexOf(".");
      const topic = p.value.slice(0, dot);
      if (!rec.topicOf.has(topic)) fail(`${p.value}: no topic ${topic} in ${rec.file}`);
      const msg = await backfill(rec, topic, t);
      const v = pick(msg, p.value.slice(dot + 1));
      if (typeof v !== "number") fail(`${p.value}: ${JSON.stringify(v)} is not a number`);
      n += 1;
    }
    for (const topic of Object.keys(panel.topics ?? {})) {
      if (!rec.topicOf.has(topic)) fail(`${id}: no topic ${topic} in ${rec.file}`);
    }
  }
  check(n > 0, `${path.basename(layoutFile)}: ${n} plotted paths resolve to numbers`);
}

// --- one run with two vehicles -------------------------------------------
const run = await open(path.join(dir, "run.mcap"));
await decodeAll(run);
const runTf = run.topicOf.get("/tf");
check(run.types.get(runTf).schema === "foxglove.FrameTransforms", "/tf is foxglove.FrameTransforms");
{
  const t = midTime(run);
  const tf = transformsOf(await backfill(run, "/tf", t));
  const children = tf.map((x) => x.child_frame_id).sort();
  check(
    JSON.stringify(children) === JSON.stringify(["vehicles/0", "vehicles/1"]) &&
      tf.every((x) => x.parent_frame_id === "bridge"),
    `seek to ${t} ns: /tf places ${children.join(", ")} under bridge`,
  );
  // Vehicle 1 drives towards -x: its frame is turned 180° about z, so its
  // +x (a following camera's forward) points along -x of the bridge (within
  // the drawn pitch, which is scaled by the deformation scale).
  const state1 = await backfill(run, "/vehicles/1/state", t);
  const q = tf.find((x) => x.child_frame_id === "vehicles/1").rotation;
  const xAxisX = 1 - 2 * (q.y * q.y + q.z * q.z);
  check(state1.speed !== undefined && xAxisX < -0.9, `vehicles/1 frame faces -x (x axis · x = ${xAxisX.toFixed(4)})`);
  const q0 = tf.find((x) => x.child_frame_id === "vehicles/0").rotation;
  check(1 - 2 * (q0.y * q0.y + q0.z * q0.z) > 0.9, "vehicles/0 frame faces +x");
  const scene = await backfill(run, "/scene", t);
  check(scene.entities.every((e) => e.frame_id === "bridge"), "/scene entities in frame bridge");
}
await plotted(run, path.join(repo, "configs", "foxglove-layout.json"));

// --- a replay of runs a and b -------------------------------------------
const replay = await open(path.join(dir, "replay.mcap"));
await decodeAll(replay);
{
  const t = midTime(replay);
  const world = transformsOf(await backfill(replay, "/tf", t));
  const roots = new Map(world.map((x) => [x.child_frame_id, x]));
  check(
    world.every((x) => x.parent_frame_id === "world") && roots.has("runs/a/bridge") && roots.has("runs/b/bridge"),
    "replay /tf: world → runs/a/bridge, runs/b/bridge",
  );
  const ya = roots.get("runs/a/bridge").translation.y;
  const yb = roots.get("runs/b/bridge").translation.y;
  check(Math.abs(ya - yb) > 0, `runs side by side: bridge a at y = ${ya}, b at y = ${yb}`);
  for (const name of ["a", "b"]) {
    const tf = transformsOf(await backfill(replay, `/runs/${name}/tf`, t));
    check(
      tf.length > 0 &&
        tf.every((x) => x.parent_frame_id === `runs/${name}/bridge` && x.child_frame_id.startsWith(`runs/${name}/vehicles/`)),
      `seek: /runs/${name}/tf places ${tf.map((x) => x.child_frame_id).join(", ")} under runs/${name}/bridge`,
    );
    const scene = await backfill(replay, `/runs/${name}/scene`, t);
    check(scene.entities.every((e) => e.frame_id === `runs/${name}/bridge`), `/runs/${name}/scene in frame runs/${name}/bridge`);
  }
  const labels = await backfill(replay, "/runs/labels", t);
  check(labels.entities.map((e) => e.texts[0].text).join(",") === "run a,run b", "labels: run a, run b");
  const attached = [];
  for await (const a of replay.reader.readAttachments()) attached.push(a.name);
  check(
    attached.includes("runs/a/config.toml") && attached.includes("runs/b/config.toml"),
    `attachments kept per run: ${attached.join(", ")}`,
  );
}
await plotted(replay, path.join(repo, "configs", "foxglove-replay-layout.json"));

// --- the README's probe path --------------------------------------------
const probes = await open(path.join(dir, "probes.mcap"));
await decodeAll(probes);
{
  const msg = await backfill(probes, "/bridge/probes", midTime(probes));
  const v = pick(msg, 'probes[:]{key=="lane1-span1"}.value.displacement');
  check(typeof v === "number", `/bridge/probes.probes[:]{key=="lane1-span1"}.value.displacement = ${v}`);
}
console.log("all Foxglove checks passed");
