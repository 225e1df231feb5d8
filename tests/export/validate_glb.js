// Runs the Khronos glTF validator on one file: node validate_glb.js TOOLS_DIR FILE.glb
// Prints the report's messages; exits 1 when it finds errors or warnings.
const fs = require("fs");
const path = require("path");
const validator = require(path.join(process.argv[2], "node_modules", "gltf-validator"));

const file = process.argv[3];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: file, maxIssues: 50 })
  .then((report) => {
    for (const m of report.issues.messages) console.log(`${m.severity} ${m.code} ${m.pointer || ""}: ${m.message}`);
    const { numErrors, numWarnings } = report.issues;
    console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings`);
    process.exit(numErrors + numWarnings > 0 ? 1 : 0);
  })
  .catch((error) => {
    console.log(`${file}: validator failed: ${error}`);
    process.exit(1);
  });
