// Bundle js/src into one classic script for the book pages (ES modules are blocked on file://).
// node build.mjs [outdir]  ->  <outdir>/normlab.js (default js/dist)
import { build } from "esbuild";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
const outdir = path.resolve(process.argv[2] ?? path.join(here, "dist"));
await build({
  entryPoints: [path.join(here, "src", "page", "index.js")],
  bundle: true,
  format: "iife",
  globalName: "normlab",
  target: ["es2020"],
  minify: true,
  legalComments: "none",
  banner: {
    js: "/* normlab-js: the teaching maths of normlab for the static book pages. MIT licence. */",
  },
  outfile: path.join(outdir, "normlab.js"),
  logLevel: "warning",
});
console.log(`wrote ${path.join(outdir, "normlab.js")}`);
