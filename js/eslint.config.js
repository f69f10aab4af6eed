// ESLint (flat config): the recommended rules for every JS file of the twin. The core (src/core/)
// runs anywhere, so it sees no browser or node globals; the page (src/page/) sees the browser's,
// the tests, tools and build scripts node's.
import js from "@eslint/js";
import globals from "globals";

export default [
  { ignores: ["dist/", "node_modules/"] },
  js.configs.recommended,
  {
    languageOptions: { ecmaVersion: "latest", sourceType: "module" },
    linterOptions: { reportUnusedDisableDirectives: "error" },
  },
  { files: ["src/page/**/*.js"], languageOptions: { globals: globals.browser } },
  {
    files: ["test/**/*.js", "tools/**/*.{js,mjs}", "*.{js,mjs}"],
    languageOptions: { globals: globals.node },
  },
];
