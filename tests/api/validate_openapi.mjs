// Checks api/openapi.yaml (or the YAML file given as the argument): prints every problem and exits
// 1 if there is one, else prints a one-line summary and exits 0.
//   node tests/api/validate_openapi.mjs [file.yaml]
// Four layers, each able to fail on its own (validate_openapi.test.mjs proves it):
//  1. YAML: the `yaml` package parses the whole file (syntax errors, duplicate keys, warnings).
//  2. OpenAPI 3.1: @seriousme/openapi-schema-validator checks the document against the official
//     OAS 3.1 JSON Schema and resolves every local $ref.
//  3. Schema Objects: the OAS 3.1 schema accepts any object as a Schema Object, so each one is
//     checked against the JSON Schema 2020-12 meta-schema with Ajv (catches 3.0 leftovers such as
//     `type: [number, null]` without quotes or `exclusiveMinimum: true`).
//  4. House rules that tie the document to how vvt-server answers (see info.description): no
//     `nullable` or schema `example` (3.0 keywords a 3.1 tool ignores), every response but 101
//     declares X-Request-Id, x-required-role on every operation and consistent with `security`,
//     401 on every operation that needs a role and 403 when it needs more than viewer (and neither
//     on public ones), 404 on every operation of a path with a parameter, 413 and 415 on every
//     operation with a request body.
import { readFileSync } from "node:fs";
import { fileURLToPath } from "node:url";
import path from "node:path";
import { parseDocument } from "yaml";
import { Validator } from "@seriousme/openapi-schema-validator";
import Ajv2020 from "ajv/dist/2020.js";

const here = path.dirname(fileURLToPath(import.meta.url));
export const defaultSpecPath = path.resolve(here, "../../api/openapi.yaml");

const METHODS = ["get", "put", "post", "delete", "patch", "head", "options", "trace"];
const ROLES = ["none", "viewer", "operator", "admin"];

// 1. YAML text -> object, or errors.
export function parseYaml(text) {
  const doc = parseDocument(text, { prettyErrors: true, uniqueKeys: true, strict: true });
  // After the first few syntax errors the rest mostly repeat them.
  const all = [...doc.errors, ...doc.warnings];
  const errors = all.slice(0, 5).map((e) => `yaml: ${e.message}`);
  if (all.length > 5) errors.push(`yaml: ... and ${all.length - 5} more`);
  return { spec: errors.length ? undefined : doc.toJS({ maxAliasCount: 0 }), errors };
}

// 2. The official OAS schema for the document's version, and $ref resolution.
async function schemaErrors(spec) {
  const validator = new Validator();
  const result = await validator.validate(structuredClone(spec));
  if (result.valid) return [];
  const errors = Array.isArray(result.errors) ? result.errors : [result.errors];
  return errors.map((e) =>
    typeof e === "string"
      ? `openapi: ${e}`
      : `openapi: ${e.instancePath || "/"} ${e.message}${e.params ? " " + JSON.stringify(e.params) : ""}`,
  );
}

// Every Schema Object with its JSON pointer: components.schemas.* and each `schema` of a
// parameter, header or media type. A schema's subschemas are the meta-schema's business.
function collectSchemas(spec) {
  const found = [];
  const pointer = (parts) => "/" + parts.map((p) => String(p).replace(/~/g, "~0").replace(/\//g, "~1")).join("/");
  for (const [name, schema] of Object.entries(spec?.components?.schemas ?? {})) {
    found.push([pointer(["components", "schemas", name]), schema]);
  }
  const walk = (node, parts) => {
    if (node === null || typeof node !== "object") return;
    for (const [key, value] of Object.entries(node)) {
      const at = [...parts, key];
      if (parts.length === 2 && parts[0] === "components" && parts[1] === "schemas") continue;
      if (key === "schema" && value !== null && typeof value === "object" && !Array.isArray(value)) {
        found.push([pointer(at), value]);
        continue;
      }
      walk(value, at);
    }
  };
  walk(spec, []);
  return found;
}

// 3. Each Schema Object against the JSON Schema 2020-12 meta-schema (the OAS 3.1 dialect adds
// only annotation keywords to it).
function metaSchemaErrors(spec) {
  const ajv = new Ajv2020({ strict: false, validateFormats: false });
  const errors = [];
  for (const [at, schema] of collectSchemas(spec)) {
    if (!ajv.validateSchema(schema)) {
      for (const e of ajv.errors ?? []) {
        errors.push(`schema ${at}${e.instancePath}: ${e.message}${e.params ? " " + JSON.stringify(e.params) : ""}`);
      }
    }
  }
  return errors;
}

function resolve(spec, node) {
  let seen = 0;
  while (node && typeof node.$ref === "string" && node.$ref.startsWith("#/") && seen++ < 20) {
    node = node.$ref
      .slice(2)
      .split("/")
      .map((p) => p.replace(/~1/g, "/").replace(/~0/g, "~"))
      .reduce((n, p) => (n === undefined ? undefined : n[p]), spec);
  }
  return node;
}

// 4. House rules.
function houseRuleErrors(spec) {
  const errors = [];
  if (!/^3\.1\.\d+$/.test(String(spec.openapi))) errors.push(`rule: openapi must be 3.1.x, not ${spec.openapi}`);
  for (const [at, schema] of collectSchemas(spec)) {
    const walk = (node, where) => {
      if (node === null || typeof node !== "object") return;
      if (!Array.isArray(node)) {
        if ("nullable" in node) errors.push(`rule: ${where}: nullable is OpenAPI 3.0; use type: [T, 'null'] or oneOf with {type: 'null'}`);
        if ("example" in node && !("properties" in node && "example" in node.properties)) {
          errors.push(`rule: ${where}: example inside a schema is OpenAPI 3.0; use examples: [...]`);
        }
      }
      for (const [key, value] of Object.entries(node)) {
        // Property names are data, not keywords.
        if (key === "properties" || key === "patternProperties" || key === "$defs") {
          for (const [name, sub] of Object.entries(value ?? {})) walk(sub, `${where}/${key}/${name}`);
        } else {
          walk(value, `${where}/${key}`);
        }
      }
    };
    walk(schema, at);
  }
  const rootSecured = (spec.security ?? []).length > 0;
  for (const [route, item] of Object.entries(spec.paths ?? {})) {
    for (const method of METHODS) {
      const op = item?.[method];
      if (!op) continue;
      const name = `${method.toUpperCase()} ${route}`;
      const responses = op.responses ?? {};
      const codes = new Set(Object.keys(responses));
      const role = op["x-required-role"];
      const secured = op.security ? op.security.length > 0 : rootSecured;
      if (!ROLES.includes(role)) {
        errors.push(`rule: ${name}: x-required-role must be one of ${ROLES.join(", ")}`);
      } else if ((role !== "none") !== secured) {
        errors.push(`rule: ${name}: x-required-role ${role} but security is ${secured ? "required" : "[]"}`);
      }
      const expect = (code, why) => {
        if (!codes.has(code)) errors.push(`rule: ${name}: no ${code} response (${why})`);
      };
      const forbid = (code, why) => {
        if (codes.has(code)) errors.push(`rule: ${name}: has a ${code} response (${why})`);
      };
      if (secured) {
        expect("401", "it needs a token");
        if (role === "operator" || role === "admin") expect("403", `it needs the ${role} role`);
        else forbid("403", "every token has at least the viewer role");
      } else {
        forbid("401", "it is public");
        forbid("403", "it is public");
      }
      const parameters = [...(item.parameters ?? []), ...(op.parameters ?? [])].map((p) => resolve(spec, p));
      if (parameters.some((p) => p?.in === "path" && p.name === "id")) expect("404", "its path names an {id}");
      if (op.requestBody) {
        expect("413", "it reads a body");
        expect("415", "it reads a body of one media type");
      }
      for (const [code, response] of Object.entries(responses)) {
        if (code === "101") continue;
        const headers = resolve(spec, response)?.headers ?? {};
        if (!headers["X-Request-Id"]) errors.push(`rule: ${name} ${code}: no X-Request-Id header`);
      }
    }
  }
  return errors;
}

// All the problems of an OpenAPI YAML text (empty: valid).
export async function validateSpecText(text) {
  const { spec, errors } = parseYaml(text);
  if (!spec) return errors;
  const schema = await schemaErrors(spec);
  return [...schema, ...metaSchemaErrors(spec), ...(schema.length ? [] : houseRuleErrors(spec))];
}

export function countOperations(spec) {
  let n = 0;
  for (const item of Object.values(spec.paths ?? {})) for (const m of METHODS) if (item?.[m]) ++n;
  return n;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const file = process.argv[2] ?? defaultSpecPath;
  const text = readFileSync(file, "utf8");
  const errors = await validateSpecText(text);
  if (errors.length) {
    for (const e of errors) console.error(e);
    console.error(`${path.relative(process.cwd(), file)}: ${errors.length} problem(s)`);
    process.exit(1);
  }
  const { spec } = parseYaml(text);
  console.log(
    `${path.relative(process.cwd(), file)}: valid OpenAPI ${spec.openapi}, ${countOperations(spec)} operations, ` +
      `${collectSchemas(spec).length} schemas checked against JSON Schema 2020-12`,
  );
}
