#!/usr/bin/env node
// validate.mjs — the Khronos glTF validator on files: node validate.mjs FILE.glb...
// Prints one line a file (errors, warnings, infos; the first few messages) and exits 1 when any
// file has an error or a warning. Needs this folder's packages (npm ci here, as the build does).
import fs from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const validator = require('gltf-validator');

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)),
                                               { uri: file, maxIssues: 100 });
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ` +
              `${i.numHints} hints`);
  for (const m of i.messages.slice(0, 8)) console.log(`  ${m.severity === 0 ? 'error' : 'note'} ${m.code} ` +
                                                        `${m.pointer || ''}: ${m.message}`);
  if (i.numErrors > 0 || i.numWarnings > 0) failed = true;
}
if (process.argv.length < 3) {
  console.error('usage: node validate.mjs FILE.glb...');
  process.exit(2);
}
process.exit(failed ? 1 : 0);
