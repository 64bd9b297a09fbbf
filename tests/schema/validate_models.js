#!/usr/bin/env node
// Validates every shipped model (models/whole_body.json, models/benchmarks/*.json) against
// docs/model.schema.json (JSON Schema draft 2020-12, ajv strict mode), and checks that a few
// deliberately broken documents are rejected, so the schema is not vacuous.
// Usage: node tests/schema/validate_models.js [REPO_ROOT]   (default: two levels above this file)
'use strict';

const fs = require('fs');
const path = require('path');

const root = path.resolve(process.argv[2] || path.join(__dirname, '..', '..'));
const Ajv2020 = require(require.resolve('ajv/dist/2020', { paths: [root, __dirname] }));

const readJson = (file) => JSON.parse(fs.readFileSync(file, 'utf8'));
const schemaFile = path.join(root, 'docs', 'model.schema.json');

let passed = 0;
let failed = 0;
const ok = (label) => { passed++; console.log(`PASS ${label}`); };
const bad = (label, why) => { failed++; console.log(`FAIL ${label}: ${why}`); };
const errorsText = (errors) =>
  (errors || []).slice(0, 8).map((e) => `${e.instancePath || '/'} ${e.message}` +
    (e.params && e.params.additionalProperty ? ` '${e.params.additionalProperty}'` : '')).join('; ');

let validate;
try {
  const ajv = new Ajv2020({ strict: true, allErrors: true });
  validate = ajv.compile(readJson(schemaFile));
} catch (e) {
  console.log(`FAIL ${path.relative(root, schemaFile)}: does not compile: ${e.message}`);
  console.log('0 passed, 1 failed');
  process.exit(1);
}

// 1. Every shipped model validates.
const benchDir = path.join(root, 'models', 'benchmarks');
const models = [path.join(root, 'models', 'whole_body.json')].concat(
  fs.readdirSync(benchDir).filter((f) => f.endsWith('.json')).sort().map((f) => path.join(benchDir, f)));
const docs = {};
for (const file of models) {
  const label = path.relative(root, file);
  let doc;
  try {
    doc = readJson(file);
  } catch (e) {
    bad(label, `unreadable JSON: ${e.message}`);
    continue;
  }
  docs[label] = doc;
  if (validate(doc)) ok(label);
  else bad(label, errorsText(validate.errors));
}

// 2. Broken documents must be rejected (built from a shipped benchmark, so only the break differs).
const base = docs[path.join('models', 'benchmarks', 'single_pulse.json')] ||
  {
    units: { length: 'cm', pressure: 'mmHg' },
    vessels: [{ id: 'v', law: 'artery', length: 10, radius: 1, wave_speed: 500 }],
  };
const broken = {
  'unknown key (vessel "lenght")': (d) => { d.vessels[0].lenght = d.vessels[0].length; },
  'negative length': (d) => { d.vessels[0].length = -1; },
  'unknown law "capillary"': (d) => { d.vessels[0].law = 'capillary'; },
  'stenosis area_reduction 1.5': (d) => {
    d.stenoses = [{ id: 's', vessel: d.vessels[0].id, length: 1, area_reduction: 1.5 }];
  },
  'stenosis without a length': (d) => { d.stenoses = [{ id: 's', vessel: d.vessels[0].id, area_reduction: 0.5 }]; },
  'a solute source with both rate and rate_table': (d) => {
    d.solutes = [{ id: 'x', unit: 'mg/L', sources: [{ site: { chamber: 'rv' }, rate: 1,
      rate_table: { t_s: [0, 1], values: [0, 1] } }] }];
  },
  'a solute source with neither rate nor rate_table': (d) => {
    d.solutes = [{ id: 'x', unit: 'mg/L', sources: [{ site: { chamber: 'rv' }, start_s: 1 }] }];
  },
};
for (const [what, breakIt] of Object.entries(broken)) {
  const d = JSON.parse(JSON.stringify(base));
  breakIt(d);
  const label = `broken document (${what}) rejected`;
  if (validate(d)) bad(label, 'the schema accepted it');
  else ok(`${label}: ${errorsText(validate.errors.slice(0, 1))}`);
}

// 3. A stenosis as docs/model-format.md declares it is accepted.
{
  const d = JSON.parse(JSON.stringify(base));
  d.stenoses = [{ id: 's', vessel: d.vessels[0].id, position: 0.5, length: 1, area_reduction: 0.75 }];
  if (validate(d)) ok('a declared stenosis accepted');
  else bad('a declared stenosis accepted', errorsText(validate.errors));
}

// 4. A solute source given as a rate table (docs/model-format.md, "Solutes") is accepted.
{
  const d = JSON.parse(JSON.stringify(base));
  d.solutes = [{ id: 'x', unit: 'mg/L', sources: [{ site: { chamber: 'rv' },
    rate_table: { t_s: [0, 0.5, 1.5], values: [0, 4, 0] } }] }];
  if (validate(d)) ok('a solute source with a rate table accepted');
  else bad('a solute source with a rate table accepted', errorsText(validate.errors));
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
