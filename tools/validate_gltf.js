#!/usr/bin/env node
// Validates glTF / GLB files with the Khronos glTF Validator (npm package `gltf-validator`) and
// prints one summary line per file: `<file> errors=N warnings=N infos=N hints=N`, then every
// error. Exits 1 when any file has an error, 2 on a usage or read failure.
// Usage: node tools/validate_gltf.js FILE... (the package is found through NODE_PATH).
const fs = require('fs');
const path = require('path');
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed: npm install gltf-validator, and put its node_modules on NODE_PATH');
  process.exit(2);
}
const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node tools/validate_gltf.js FILE...');
  process.exit(2);
}
(async () => {
  let failed = false;
  for (const file of files) {
    let bytes;
    try {
      bytes = fs.readFileSync(file);
    } catch (e) {
      console.error(`${file}: ${e.message}`);
      process.exit(2);
    }
    const report = await validator.validateBytes(new Uint8Array(bytes), {
      uri: path.basename(file),
      maxIssues: 1000,
      externalResourceFunction: (uri) =>
        new Promise((resolve, reject) => {
          fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) => (err ? reject(err.toString()) : resolve(data)));
        }),
    });
    const i = report.issues;
    console.log(`${file} errors=${i.numErrors} warnings=${i.numWarnings} infos=${i.numInfos} hints=${i.numHints}`);
    for (const m of i.messages) {
      if (m.severity === 0) {
        console.log(`  error ${m.code} at ${m.pointer || ''}: ${m.message}`);
      }
    }
    if (i.numErrors > 0) failed = true;
  }
  process.exit(failed ? 1 : 0);
})().catch((e) => {
  console.error(`validation failed: ${e}`);
  process.exit(2);
});
