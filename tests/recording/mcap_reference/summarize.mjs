// Reads an MCAP file with the MCAP project's reference reader (@mcap/core) and prints what it
// found as one JSON object, for the recording tests to compare with what they wrote.
//
//   node summarize.mjs FILE [--messages] [--stream]
//
// A file that ends with the magic is read with McapIndexedReader (footer, summary, chunk
// indexes; every CRC checked, the data section's too); any other file, or with --stream, with
// McapStreamReader, which yields the records of every complete chunk and stops where the file
// is cut. --messages adds every message with its data decoded as JSON. Exits 1 with the
// reference reader's error on stderr when it refuses the file.
import { crc32 } from "@foxglove/crc";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { open, readFile } from "node:fs/promises";

const MAGIC = [0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a];
const args = process.argv.slice(2);
const file = args.find((a) => !a.startsWith("--"));
const withMessages = args.includes("--messages");
const forceStream = args.includes("--stream");
if (!file) {
  process.stderr.write("usage: node summarize.mjs FILE [--messages] [--stream]\n");
  process.exit(2);
}

const text = new TextDecoder("utf-8", { fatal: true });
const big = (v) => v.toString();
const schemaOut = (s) => ({ id: s.id, name: s.name, encoding: s.encoding, data: text.decode(s.data) });
const channelOut = (c) => ({
  id: c.id,
  topic: c.topic,
  schemaId: c.schemaId,
  messageEncoding: c.messageEncoding,
  metadata: Object.fromEntries(c.metadata),
});
const messageOut = (m) => ({
  channelId: m.channelId,
  sequence: m.sequence,
  logTime: big(m.logTime),
  publishTime: big(m.publishTime),
  data: JSON.parse(text.decode(m.data)),
});
const attachmentOut = (a) => ({
  name: a.name,
  mediaType: a.mediaType,
  size: a.data.byteLength,
  logTime: big(a.logTime),
  createTime: big(a.createTime),
  data: text.decode(a.data),
});
const metadataOut = (m) => ({ name: m.name, metadata: Object.fromEntries(m.metadata) });

function emptySummary(reader) {
  return {
    reader,
    complete: false,
    profile: "",
    library: "",
    schemas: [],
    channels: [],
    messageCount: 0,
    messageCounts: {},
    attachments: [],
    metadata: [],
    statistics: null,
    chunkCount: 0,
    dataSectionCrcChecked: false,
    ...(withMessages ? { messages: [] } : {}),
  };
}

function countMessage(out, m) {
  out.messageCount += 1;
  out.messageCounts[m.channelId] = (out.messageCounts[m.channelId] ?? 0) + 1;
  if (withMessages) out.messages.push(messageOut(m));
}

async function indexed(path) {
  const handle = await open(path, "r");
  try {
    const size = BigInt((await handle.stat()).size);
    const readable = {
      size: async () => size,
      read: async (offset, length) => {
        const buffer = new Uint8Array(Number(length));
        const { bytesRead } = await handle.read(buffer, 0, buffer.byteLength, Number(offset));
        if (bytesRead !== buffer.byteLength) throw new Error(`short read at ${offset}`);
        return buffer;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable });
    const out = emptySummary("indexed");
    out.complete = true;
    out.profile = reader.header.profile;
    out.library = reader.header.library;
    out.schemas = [...reader.schemasById.values()].map(schemaOut);
    out.channels = [...reader.channelsById.values()].map(channelOut);
    out.chunkCount = reader.chunkIndexes.length;
    const s = reader.statistics;
    if (s) {
      out.statistics = {
        messageCount: big(s.messageCount),
        schemaCount: s.schemaCount,
        channelCount: s.channelCount,
        attachmentCount: s.attachmentCount,
        metadataCount: s.metadataCount,
        chunkCount: s.chunkCount,
        messageStartTime: big(s.messageStartTime),
        messageEndTime: big(s.messageEndTime),
        channelMessageCounts: Object.fromEntries([...s.channelMessageCounts].map(([k, v]) => [k, big(v)])),
      };
    }
    for await (const m of reader.readMessages({ validateCrcs: true })) countMessage(out, m);
    for await (const a of reader.readAttachments({ validateCrcs: true })) out.attachments.push(attachmentOut(a));
    for await (const m of reader.readMetadata()) out.metadata.push(metadataOut(m));
    if (reader.dataSectionCrc !== undefined) {
      const data = await readable.read(0n, reader.dataEndOffset);
      const computed = crc32(data);
      if (computed !== reader.dataSectionCrc)
        throw new Error(`data section CRC ${computed} differs from the stored ${reader.dataSectionCrc}`);
      out.dataSectionCrcChecked = true;
    }
    return out;
  } finally {
    await handle.close();
  }
}

async function streamed(path) {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(await readFile(path));
  const out = emptySummary("stream");
  const schemas = new Map();
  const channels = new Map();
  for (let record; (record = reader.nextRecord()); ) {
    switch (record.type) {
      case "Header":
        out.profile = record.profile;
        out.library = record.library;
        break;
      case "Schema":
        schemas.set(record.id, schemaOut(record));
        break;
      case "Channel":
        channels.set(record.id, channelOut(record));
        break;
      case "Message":
        countMessage(out, record);
        break;
      case "Attachment":
        out.attachments.push(attachmentOut(record));
        break;
      case "Metadata":
        out.metadata.push(metadataOut(record));
        break;
      default:
        break;
    }
  }
  out.complete = reader.done();
  out.schemas = [...schemas.values()];
  out.channels = [...channels.values()];
  return out;
}

async function main() {
  const bytes = await readFile(file);
  const endsWithMagic =
    bytes.byteLength >= 16 && MAGIC.every((b, i) => bytes[bytes.byteLength - 8 + i] === b);
  const out = !forceStream && endsWithMagic ? await indexed(file) : await streamed(file);
  process.stdout.write(JSON.stringify(out) + "\n");
}

main().catch((e) => {
  process.stderr.write(`${file}: ${e?.message ?? e}\n`);
  process.exit(1);
});
