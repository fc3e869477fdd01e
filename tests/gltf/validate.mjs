// Runs the Khronos glTF-Validator (npm package gltf-validator, installed by
// scripts/install-deps.sh into scripts/npm/node_modules) on one file and prints one line
// of JSON: {"errors", "warnings", "animationCount", "hasSkins", "messages": [...]}.
// Exit status 0 when the file has no error, 1 when it has, 2 when it cannot be read.
//   node validate.mjs VALIDATOR_DIR FILE
import fs from 'fs';
import path from 'path';
import { pathToFileURL } from 'url';

const [dir, file] = process.argv.slice(2);
if (!dir || !file) {
    console.log(JSON.stringify({ error: 'usage: node validate.mjs VALIDATOR_DIR FILE' }));
    process.exit(2);
}
let validator;
try {
    validator = await import(pathToFileURL(path.join(dir, 'module.mjs')).href);
} catch (e) {
    console.log(JSON.stringify({ error: `gltf-validator not found in ${dir}: run scripts/install-deps.sh` }));
    process.exit(2);
}
let bytes;
try {
    bytes = new Uint8Array(fs.readFileSync(file));
} catch (e) {
    console.log(JSON.stringify({ error: `${file}: ${e.message}` }));
    process.exit(2);
}
const report = await validator.validateBytes(bytes, {
    maxIssues: 0,
    // A .gltf's external resources would be read beside it; tarsus embeds everything.
    externalResourceFunction: (uri) => Promise.reject(new Error(`external resource ${uri}`)),
});
const messages = report.issues.messages
    .filter((m) => m.severity <= 1)
    .slice(0, 8)
    .map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer || ''}: ${m.message}`);
console.log(JSON.stringify({
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    animationCount: report.info ? report.info.animationCount : 0,
    hasSkins: report.info ? report.info.hasSkins : false,
    messages,
}));
process.exit(report.issues.numErrors > 0 ? 1 : 0);
