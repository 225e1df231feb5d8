// What the Node tests that drive headless Chromium share: argument parsing, "ok -" reporting,
// Playwright (from viewer/web's node_modules, the only npm install the build makes) on Debian's
// chromium, and ctest's skip code when that browser is missing.
import { existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const SKIPPED = 77;  // ctest's SKIP_RETURN_CODE in the tests' CMakeLists.txt
const here = path.dirname(fileURLToPath(import.meta.url));
export const webDir = path.join(here, '../../viewer/web');
export const requireFromWeb = createRequire(path.join(webDir, 'package.json'));

// `--key value` pairs; every name in `required` must be given.
export function parseArgs(argv, required) {
  const args = {};
  for (let i = 0; i < argv.length; i += 2) args[argv[i].replace(/^--/, '')] = argv[i + 1];
  for (const key of required) if (!args[key]) throw new Error(`missing --${key}`);
  return args;
}

export function check(condition, message) {
  if (!condition) throw new Error(message);
  console.log(`ok - ${message}`);
}

// Runs `body(browser)` in headless Chromium started with the extra command-line `flags`; returns
// 0, or SKIPPED without calling `body` when there is no Chromium.
export async function withChromium(flags, body) {
  const executablePath = process.env.TROUPE_CHROMIUM || '/usr/bin/chromium';
  if (!existsSync(executablePath)) {
    console.log(`skipped: no Chromium at ${executablePath} (apt-get install chromium, or set TROUPE_CHROMIUM)`);
    return SKIPPED;
  }
  const { chromium } = requireFromWeb('playwright-core');
  const browser = await chromium.launch({ executablePath, headless: true, args: flags });
  try {
    await body(browser);
  } finally {
    await browser.close();
  }
  return 0;
}

// The page's uncaught exceptions and console errors, collected as they happen.
export function collectErrors(page) {
  const errors = [];
  page.on('pageerror', (error) => errors.push(error.message));
  page.on('console', (message) => { if (message.type() === 'error') errors.push(message.text()); });
  return errors;
}

// Exits with main's code, or 1 after printing the first failed check.
export function runTest(main) {
  main().then((code) => process.exit(code), (error) => {
    console.error(`not ok - ${error.message}`);
    process.exit(1);
  });
}
