#!/usr/bin/env bash
# The API description check: api/openapi.yaml must be valid OpenAPI 3.1 and follow the house
# rules of tests/api/validate_openapi.mjs, and copies broken on purpose must be rejected
# (validate_openapi.test.mjs). Needs Node and the npm packages of package-lock.json (the validator,
# yaml, ajv), which deploy/install-deps.sh installs; installs them here when they are missing.
# Usage: bash tests/api/run.sh   (about 10 s)
set -euo pipefail
cd "$(dirname "$0")/../.."
command -v node >/dev/null || { echo "tests/api: node is not installed (deploy/install-deps.sh)" >&2; exit 1; }
if [[ ! -f node_modules/.package-lock.json || package-lock.json -nt node_modules/.package-lock.json ||
  ! -d node_modules/@seriousme/openapi-schema-validator ]]; then
  npm ci --no-audit --no-fund --loglevel=error
fi
node tests/api/validate_openapi.mjs
node --test --test-reporter=spec tests/api/validate_openapi.test.mjs
