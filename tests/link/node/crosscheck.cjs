#!/usr/bin/env node
// Independent MAVLink 2 implementation (npm package node-mavlink) used by tests/link/test_node_mavlink.cpp.
//
//   node crosscheck.cjs decode FILE   decodes the frames in FILE; one JSON line per frame
//                                     {"msgid", "seq", "sysid", "compid", "len", "fields": {xml_name: value}}
//                                     then {"summary": {"valid", "invalid", "unknown"}}
//   node crosscheck.cjs encode FILE   writes frames serialised by node-mavlink to FILE and prints the
//                                     same JSON lines for them (what was meant to be sent)
'use strict';

const fs = require('node:fs');
const { Readable } = require('node:stream');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

function fieldsOf(data, clazz) {
  const out = {};
  for (const f of clazz.FIELDS) {
    const v = data[f.name];
    out[f.source] = typeof v === 'bigint' ? Number(v) : v;
  }
  return out;
}

function line(header, len, fields) {
  return JSON.stringify({ msgid: header.msgid, seq: header.seq, sysid: header.sysid, compid: header.compid, len, fields });
}

function decode(file) {
  const splitter = new MavLinkPacketSplitter();
  const parser = new MavLinkPacketParser();
  const lines = [];
  parser.on('data', (packet) => {
    const clazz = REGISTRY[packet.header.msgid];
    if (!clazz) return;
    const data = packet.protocol.data(packet.payload, clazz);
    lines.push(line(packet.header, packet.header.payloadLength, fieldsOf(data, clazz)));
  });
  parser.on('end', () => {
    for (const l of lines) console.log(l);
    console.log(JSON.stringify({
      summary: {
        valid: splitter.validPackages,
        invalid: splitter.invalidPackages,
        unknown: splitter.unknownPackagesCount,
      },
    }));
  });
  Readable.from([fs.readFileSync(file)]).pipe(splitter).pipe(parser);
}

function encode(file) {
  const protocol = new MavLinkProtocolV2(255, 190);
  const messages = [];

  const hb = new minimal.Heartbeat();
  hb.type = 12; // MAV_TYPE_SUBMARINE
  hb.autopilot = 3; // MAV_AUTOPILOT_ARDUPILOTMEGA
  hb.baseMode = 129;
  hb.customMode = 19;
  hb.systemStatus = 4;
  hb.mavlinkVersion = 3;
  messages.push(hb);

  const values = [[1000, 0, 500, -1000], [-437, 12, 0, 999], [0, 0, 1000, 1], [0, 0, 0, 0], [32767, -1, 500, 250]];
  values.forEach(([x, y, z, r], i) => {
    const m = new common.ManualControl();
    m.target = 1;
    m.x = x; m.y = y; m.z = z; m.r = r;
    m.buttons = i === 1 ? 0x8001 : 0;
    m.buttons2 = i === 2 ? 3 : 0;
    m.enabledExtensions = 0;
    m.s = 0; m.t = i === 4 ? -5 : 0;
    m.aux1 = 0; m.aux2 = 0; m.aux3 = 0; m.aux4 = 0; m.aux5 = 0; m.aux6 = i === 2 ? 77 : 0;
    messages.push(m);
  });

  const rc = new common.RcChannelsOverride();
  rc.targetSystem = 1;
  rc.targetComponent = 1;
  const pulses = [1500, 1500, 1100, 1900, 1700, 1500, 65535, 65535, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1234];
  pulses.forEach((p, i) => { rc[`chan${i + 1}Raw`] = p; });
  messages.push(rc);

  const buffers = [];
  messages.forEach((m, seq) => {
    const buffer = protocol.serialize(m, seq);
    buffers.push(buffer);
    const header = protocol.header(buffer);
    console.log(line(header, header.payloadLength, fieldsOf(m, m.constructor)));
  });
  fs.writeFileSync(file, Buffer.concat(buffers));
}

const [mode, file] = process.argv.slice(2);
if (mode === 'decode' && file) decode(file);
else if (mode === 'encode' && file) encode(file);
else {
  console.error('usage: crosscheck.cjs decode|encode FILE');
  process.exit(2);
}
