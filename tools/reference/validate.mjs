#!/usr/bin/env node
// Usage: node tools/reference/validate.mjs FILE(.gltf|.glb)
// Runs the Khronos glTF-Validator (npm `gltf-validator`, validateBytes) and prints a JSON
// summary {file, numErrors, numWarnings, numInfos, numHints, truncated, messages:[...]}.
// Exit status: 0 = no errors (warnings allowed), 1 = numErrors > 0, 2 = could not run.
import fs from 'node:fs';
import path from 'node:path';
import validator from 'gltf-validator';

const file = process.argv[2];
if (!file || process.argv.length > 3) {
  process.stderr.write('usage: node validate.mjs FILE\n');
  process.exit(2);
}
try {
  const bytes = new Uint8Array(fs.readFileSync(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // unlimited
    writeTimestamp: false,
    // external buffers / images next to the file; data: URIs are handled by the validator
    externalResourceFunction: (uri) =>
      fs.promises.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
  });
  const issues = report.issues;
  const summary = {
    file,
    validatorVersion: report.validatorVersion,
    numErrors: issues.numErrors,
    numWarnings: issues.numWarnings,
    numInfos: issues.numInfos,
    numHints: issues.numHints,
    truncated: issues.truncated,
    // severity: 0 = error, 1 = warning, 2 = info, 3 = hint
    messages: issues.messages,
  };
  process.stdout.write(JSON.stringify(summary, null, 1) + '\n');
  process.exit(issues.numErrors > 0 ? 1 : 0);
} catch (e) {
  process.stderr.write(`validate.mjs: ${e && e.stack ? e.stack : e}\n`);
  process.exit(2);
}
