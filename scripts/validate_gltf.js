#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm package gltf-validator) on .glb / .gltf files, offline.
//
// usage: node scripts/validate_gltf.js FILE... [--modules DIR]
//   DIR: folder holding node_modules/gltf-validator (default: <repo>/.tools/node, as installed by
//        scripts/setup.sh).
// stdout: one line per FILE, in order: "numErrors numWarnings numInfos numHints".
// stderr: one line per error or warning ("FILE: CODE severity pointer: message").
// exit: 0 when no file has errors, 1 when some file has errors, 2 when the validator is missing or
//       a file cannot be read or parsed at all (its line is then "-1 -1 -1 -1").
// A .gltf that references a side-car .bin (relative URI) gets it through externalResourceFunction:
// the URI is percent-decoded and resolved against the folder of the .gltf.
'use strict';
const fs = require('fs');
const path = require('path');

const args = process.argv.slice(2);
const files = [];
let modules = path.resolve(__dirname, '..', '.tools', 'node');
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--modules' && i + 1 < args.length) modules = path.resolve(args[++i]);
  else files.push(args[i]);
}
if (files.length === 0) { console.error('usage: validate_gltf.js FILE... [--modules DIR]'); process.exit(2); }

let validator;
try {
  validator = require(path.join(modules, 'node_modules', 'gltf-validator'));
} catch (e) {
  console.error('gltf-validator not found under ' + modules + ' (run scripts/setup.sh)');
  process.exit(2);
}

const names = ['error', 'warning', 'info', 'hint'];

async function validateOne(file) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const dir = path.dirname(path.resolve(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0,  // 0 = unlimited
    externalResourceFunction: (uri) => new Promise((resolve, reject) => {
      const p = path.resolve(dir, decodeURIComponent(uri));
      fs.readFile(p, (err, data) => (err ? reject(err.toString()) : resolve(new Uint8Array(data))));
    }),
  });
  const is = report.issues;
  for (const m of is.messages) {
    if (m.severity <= 1) {
      console.error(file + ': ' + m.code + ' ' + names[m.severity] + ' ' + (m.pointer || '') + ': ' + m.message);
    }
  }
  return is;
}

(async () => {
  let code = 0;
  for (const file of files) {
    try {
      const is = await validateOne(file);
      console.log(is.numErrors + ' ' + is.numWarnings + ' ' + is.numInfos + ' ' + is.numHints);
      if (is.numErrors > 0 && code === 0) code = 1;
    } catch (e) {
      console.error('validator could not process ' + file + ': ' + e);
      console.log('-1 -1 -1 -1');
      code = 2;
    }
  }
  process.exit(code);
})();
