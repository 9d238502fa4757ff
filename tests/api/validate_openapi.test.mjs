// api/openapi.yaml passes tests/api/validate_openapi.mjs, and copies broken on purpose (built in
// memory from it) do not: each layer of the check is shown to fail.
//   node --test tests/api/
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { test } from "node:test";
import { stringify } from "yaml";
import { countOperations, defaultSpecPath, parseYaml, validateSpecText } from "./validate_openapi.mjs";

const text = readFileSync(defaultSpecPath, "utf8");
const { spec } = parseYaml(text);

// The errors of the spec after `change` edits a deep copy of it.
async function errorsAfter(change) {
  const copy = structuredClone(spec);
  change(copy);
  return validateSpecText(stringify(copy));
}

function assertRejected(errors, pattern) {
  assert.ok(errors.length > 0, "the broken copy was accepted");
  assert.ok(
    errors.some((e) => pattern.test(e)),
    `no error matches ${pattern}; got:\n${errors.slice(0, 10).join("\n")}`,
  );
}

test("api/openapi.yaml is valid OpenAPI 3.1 and follows the house rules", async () => {
  const errors = await validateSpecText(text);
  assert.deepEqual(errors, []);
  assert.equal(spec.openapi, "3.1.0");
  assert.ok(countOperations(spec) > 50, `only ${countOperations(spec)} operations`);
});

test("the YAML layer rejects a duplicate key and a syntax error", async () => {
  assertRejected(await validateSpecText(text.replace("\npaths:\n", "\ninfo: {title: again}\npaths:\n")), /^yaml: .*[Mm]ap keys must be unique/);
  assertRejected(await validateSpecText(text.replace("security: []", "security: [")), /^yaml: /);
});

test("the OpenAPI schema rejects a response without a description", async () => {
  const errors = await errorsAfter((s) => {
    delete s.paths["/api/v1/jobs/{id}"].get.responses["200"].description;
  });
  assertRejected(errors, /^openapi: .*description/);
});

test("the OpenAPI schema rejects a path parameter that is not required", async () => {
  const errors = await errorsAfter((s) => {
    s.paths["/api/v1/families/{id}/models/{model_id}"].parameters[1].required = false;
  });
  assertRejected(errors, /^openapi: /);
});

test("$ref resolution rejects a reference to a missing schema", async () => {
  const errors = await errorsAfter((s) => {
    s.components.schemas.Job.properties.request = { $ref: "#/components/schemas/NoSuchSchema" };
  });
  assertRejected(errors, /NoSuchSchema/);
});

test("an OpenAPI 3.0 version string is rejected", async () => {
  const errors = await errorsAfter((s) => {
    s.openapi = "3.0.3";
  });
  assertRejected(errors, /^(openapi|rule): /);
});

test("the meta-schema rejects 3.0-style nullability and exclusive bounds", async () => {
  // An unquoted null in a type array is YAML null, not the type name 'null'.
  assertRejected(
    await errorsAfter((s) => {
      s.components.schemas.Token.properties.revoked_at = { type: ["string", null] };
    }),
    /^schema \/components\/schemas\/Token\/properties\/revoked_at\/type/,
  );
  assertRejected(
    await errorsAfter((s) => {
      s.components.parameters.limit.schema = { type: "integer", minimum: 0, exclusiveMinimum: true };
    }),
    /^schema \/components\/parameters\/limit\/schema\/exclusiveMinimum/,
  );
});

test("the house rules reject nullable and a schema example", async () => {
  assertRejected(
    await errorsAfter((s) => {
      s.components.schemas.Job.properties.error = { type: "string", nullable: true };
    }),
    /^rule: \/components\/schemas\/Job\/properties\/error: nullable/,
  );
  assertRejected(
    await errorsAfter((s) => {
      s.components.schemas.ModelRef.properties.model_id.example = 3;
    }),
    /^rule: .*ModelRef\/properties\/model_id: example/,
  );
});

test("the house rules reject an operation without responses (3.1 itself allows that)", async () => {
  const errors = await errorsAfter((s) => {
    delete s.paths["/api/v1/jobs/{id}/cancel"].post.responses;
  });
  assertRejected(errors, /^rule: POST \/api\/v1\/jobs\/\{id\}\/cancel: no 401/);
});

test("the house rules reject missing 401/403/404/413/415 and a role that contradicts security", async () => {
  const cases = [
    [(s) => delete s.paths["/api/v1/whoami"].get.responses["401"], /GET \/api\/v1\/whoami: no 401/],
    [(s) => delete s.paths["/api/v1/tokens"].post.responses["403"], /POST \/api\/v1\/tokens: no 403/],
    [(s) => (s.paths["/api/v1/jobs"].get.responses["403"] = { $ref: "#/components/responses/Forbidden" }), /GET \/api\/v1\/jobs: has a 403/],
    [(s) => (s.paths["/api/v1/health"].get.responses["401"] = { $ref: "#/components/responses/Unauthorized" }), /GET \/api\/v1\/health: has a 401/],
    [(s) => delete s.paths["/api/v1/models/{id}"].delete.responses["404"], /DELETE \/api\/v1\/models\/\{id\}: no 404/],
    [(s) => delete s.paths["/api/v1/families"].post.responses["413"], /POST \/api\/v1\/families: no 413/],
    [(s) => delete s.paths["/api/v1/experiments"].post.responses["415"], /POST \/api\/v1\/experiments: no 415/],
    [(s) => (s.paths["/metrics"].get["x-required-role"] = "viewer"), /GET \/metrics: x-required-role viewer but security is \[\]/],
    [(s) => delete s.paths["/api/v1/jobs"].post["x-required-role"], /POST \/api\/v1\/jobs: x-required-role must be/],
  ];
  for (const [change, pattern] of cases) assertRejected(await errorsAfter(change), pattern);
});

test("the house rules reject a response without X-Request-Id", async () => {
  assertRejected(
    await errorsAfter((s) => {
      delete s.components.responses.Problem.headers;
    }),
    /^rule: GET \/api\/v1\/jobs\/\{id\} 404: no X-Request-Id header/,
  );
  assertRejected(
    await errorsAfter((s) => {
      delete s.paths["/api/v1/models"].post.responses["201"].headers["X-Request-Id"];
    }),
    /^rule: POST \/api\/v1\/models 201: no X-Request-Id header/,
  );
});
