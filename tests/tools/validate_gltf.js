// Validate glTF/GLB files with the Khronos glTF-Validator (npm package gltf-validator).
// Usage: node validate_gltf.js FILE...   Prints one JSON report per line.
// The module is looked up through NODE_PATH, set by the test that runs this script.
const fs = require("fs");
const validator = require("gltf-validator");

async function main() {
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(data, { maxIssues: 200 });
    console.log(JSON.stringify({ file, issues: report.issues }));
  }
}
main().catch((err) => { console.error(String(err)); process.exit(3); });
