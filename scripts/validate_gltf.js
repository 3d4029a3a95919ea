#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm package gltf-validator) on one .glb or .gltf file, offline.
//
// usage: node scripts/validate_gltf.js FILE [--modules DIR]
//   DIR: folder holding node_modules/gltf-validator (default: <repo>/.tools/node, as installed by
//        scripts/setup.sh).
// stdout, first line: "numErrors numWarnings" (then "numInfos numHints" on a second line).
// stderr: one line per error or warning ("CODE severity pointer: message").
// exit: 0 when there are no errors, 1 when there are errors, 2 when the validator is missing or the
//       file cannot be read or parsed at all.
// A .gltf that references a side-car .bin (relative URI) gets it through externalResourceFunction:
// the URI is percent-decoded and resolved against the folder of the .gltf.
'use strict';
const fs = require('fs');
const path = require('path');

const args = process.argv.slice(2);
let file = null;
let modules = path.resolve(__dirname, '..', '.tools', 'node');
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--modules' && i + 1 < args.length) modules = path.resolve(args[++i]);
  else if (file === null) file = args[i];
  else { console.error('usage: validate_gltf.js FILE [--modules DIR]'); process.exit(2); }
}
if (file === null) { console.error('usage: validate_gltf.js FILE [--modules DIR]'); process.exit(2); }

let validator;
try {
  validator = require(path.join(modules, 'node_modules', 'gltf-validator'));
} catch (e) {
  console.error('gltf-validator not found under ' + modules + ' (run scripts/setup.sh)');
  process.exit(2);
}

let bytes;
try {
  bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
  console.error('cannot read ' + file + ': ' + e.message);
  process.exit(2);
}

const dir = path.dirname(path.resolve(file));
validator.validateBytes(bytes, {
  uri: path.basename(file),
  maxIssues: 0,  // 0 = unlimited
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    const p = path.resolve(dir, decodeURIComponent(uri));
    fs.readFile(p, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
  }),
}).then((report) => {
  const is = report.issues;
  console.log(is.numErrors + ' ' + is.numWarnings);
  console.log(is.numInfos + ' ' + is.numHints);
  const names = ['error', 'warning', 'info', 'hint'];
  for (const m of is.messages) {
    if (m.severity <= 1) {
      console.error(m.code + ' ' + names[m.severity] + ' ' + (m.pointer || '') + ': ' + m.message);
    }
  }
  process.exit(is.numErrors > 0 ? 1 : 0);
}, (err) => {
  console.error('validator could not process ' + file + ': ' + err);
  process.exit(2);
});
