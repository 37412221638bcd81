// Renders LaTeX math with KaTeX, strictly, for tests/test_latex.py: reads a JSON array of strings
// on stdin, writes a JSON array with {html} or {error} for each on stdout. --display: display mode.
"use strict";
const katex = require("katex");

const options = { throwOnError: true, strict: "error", output: "html", displayMode: process.argv.includes("--display") };
let input = "";
process.stdin.setEncoding("utf8");
process.stdin.on("data", (chunk) => { input += chunk; });
process.stdin.on("end", () => {
  const results = JSON.parse(input).map((latex) => {
    try {
      return { html: katex.renderToString(latex, options) };
    } catch (error) {
      return { error: String(error.message || error) };
    }
  });
  process.stdout.write(JSON.stringify(results));
});
