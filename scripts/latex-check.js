// Typesets each LaTeX file given (the output of `kinodyn symbolic --format
// latex`) with KaTeX, failing on any error: kinodyn's LaTeX must typeset.
// Usage: node scripts/latex-check.js KATEX_DIR FILE...
'use strict';
const fs = require('fs');
const path = require('path');
const [katexDir, ...files] = process.argv.slice(2);
const katex = require(path.resolve(katexDir, 'node_modules', 'katex'));
let failed = 0;
for (const file of files) {
  // TeX comment lines (the header) are not part of the formula
  const src = fs.readFileSync(file, 'utf8')
    .split('\n')
    .filter((l) => !l.startsWith('%'))
    .join('\n');
  try {
    const html = katex.renderToString(src, {
      displayMode: true,
      throwOnError: true,
      strict: 'error',
      // the expansion limit guards against runaway macros; these are long
      maxExpand: 1e7,
    });
    if (!html.includes('katex-display')) throw new Error('no display math rendered');
    console.log(`latex-check: ${file}: typesets (${src.length} characters)`);
  } catch (e) {
    console.error(`latex-check: ${file}: ${e.message}`);
    failed = 1;
  }
}
process.exit(failed);
