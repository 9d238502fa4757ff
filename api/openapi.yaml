openapi: 3.1.0
info:
  title: vvtlab design server
  version: 0.1.0
  description: |
    REST API of vvt-server: experiments (CSV import and export), identification, design and
    analysis jobs, models and model families, controllers, benches, tokens.
    Every path below is served, and every served route is listed here (a test checks both).
    Errors are application/problem+json (RFC 9457) with an extra member "field" naming the
    offending input. Every /api/v1 resource needs "Authorization: Bearer <token>"; reading needs
    the viewer role, writing operator, benches and tokens admin. Lists take ?limit= (1..1000,
    default 100) and ?offset= and answer {"items", "total", "limit", "offset", "next"}.
    Every response carries X-Request-Id: the request's own X-Request-Id when it is 1..128
    characters of [A-Za-z0-9._:-], else one the server made; a problem body repeats it as
    "request_id", and the server's log line for the request names it.
    Any route may answer 400 (an unknown query parameter, a malformed id) and 503 with
    Retry-After (past --max-connections or --max-connections-per-client, or the database file
    locked by another connection); a route that needs a role answers 401 without a valid token
    and, when it needs more than viewer, 403 for a token of a lower role (x-required-role names
    the role; every token has at least viewer). A JSON body is at most 1 MiB (413) and must be
    sent as application/json (415). String maxLength values are the server's limits in bytes of
    UTF-8; a longer value is 422.
servers:
  - url: /
security:
  - bearer: []
paths:
  /api/v1/health:
    get:
      x-required-role: none
      summary: Liveness, database state and schema (migration) version
      security: []
      responses:
        '200':
          description: Healthy
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Health'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '503':
          description: >-
            Database unavailable (application/json, the health report), or past the connection
            caps (application/problem+json, with Retry-After)
          headers:
            X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
            Retry-After: {$ref: '#/components/headers/Retry-After'}
          content:
            application/json: {schema: {$ref: '#/components/schemas/Health'}}
            application/problem+json: {schema: {$ref: '#/components/schemas/Problem'}}
  /metrics:
    get:
      x-required-role: none
      summary: Prometheus metrics (requests by route and status, latency, jobs, database size)
      security: []
      responses:
        '200':
          description: Prometheus text exposition format
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {text/plain: {schema: {type: string}}}
        '400': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/openapi.yaml:
    get:
      x-required-role: none
      summary: This document
      security: []
      responses:
        '200':
          description: OpenAPI 3.1 YAML
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/yaml: {schema: {type: string}}}
        '400': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/whoami:
    get:
      x-required-role: viewer
      summary: The caller's token (id, name, role), so that a UI can show what the role allows
      responses:
        '200':
          description: The principal
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object, properties: {token_id: {type: integer}, name: {type: string}, role: {type: string, enum: [viewer, operator, admin]}}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/tokens:
    get:
      x-required-role: admin
      summary: List tokens (never their secrets); admin
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: admin
      summary: Create a token; the secret is in the response only; admin
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name, role]
              properties:
                name: {type: string, minLength: 1, maxLength: 100}
                role: {type: string, enum: [viewer, operator, admin]}
      responses:
        '201':
          description: Created
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Token'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/tokens/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: admin
      summary: One token; admin
      responses:
        '200':
          description: The token
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Token'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: admin
      summary: Revoke a token; admin
      responses:
        '204':
          description: Revoked
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/benches:
    get:
      x-required-role: viewer
      summary: List benches (agents) with their status
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: admin
      summary: Register a bench; the response holds its agent token (shown once); admin
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name]
              properties:
                name: {type: string, minLength: 1, maxLength: 100, description: Unique among benches (409)}
                driver: {type: string, enum: [sim, udp, replay, real], default: sim}
                description: {type: string, maxLength: 1000}
                operating_point: {$ref: '#/components/schemas/OperatingPointInput'}
      responses:
        '201':
          description: Created
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Bench'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/benches/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One bench
      responses:
        '200':
          description: The bench
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Bench'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: admin
      summary: Remove a bench without experiments or deployments; admin
      responses:
        '204':
          description: Removed
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/benches/{id}/token:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: admin
      summary: Issue a new agent token for the bench (shown once); the old one stops authenticating; admin
      responses:
        '200':
          description: The bench with its new agent_token
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Bench'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/benches/{id}/experiments:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Start a plan on the bench's connected agent; operator. The agent streams the samples.
      parameters:
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [plan]
              properties:
                plan: {type: object, description: "prbs_id, step_test (controller, or controller_id, or none: the deployed one) or open_loop; see api/asyncapi.yaml"}
                name: {type: string, maxLength: 200}
                seed: {type: integer, minimum: 0}
      responses:
        '201':
          description: Started (status running)
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}, Idempotent-Replayed: {$ref: '#/components/headers/Idempotent-Replayed'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/benches/{id}/stop:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Stop what runs on the bench; operator
      responses:
        '202':
          description: Sent to the agent
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                properties:
                  bench_id: {type: integer}
                  experiment_id: {type: [integer, 'null'], description: The experiment that was running, if any}
                  status: {type: string, enum: [stopping]}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/benches/{id}/operating-point:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Move a simulated bench's operating point; operator
      requestBody:
        required: true
        content: {application/json: {schema: {$ref: '#/components/schemas/OperatingPointInput'}}}
      responses:
        '202':
          description: Sent to the agent
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                properties:
                  bench_id: {type: integer}
                  operating_point: {type: object, properties: {rpm: {type: number}, oil_psi: {type: number}, oil_temp_c: {type: number}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/benches/{id}/faults:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: Faults the bench's agent reported (fallback to the baseline PI), newest first
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/agents/connect:
    get:
      x-required-role: none
      summary: The bench agents' WebSocket (api/asyncapi.yaml); authenticated by the bench's agent token
      security: []
      responses:
        '101': {description: 'Switching protocols: the agent then sends its hello with the bench token'}
        '426': {$ref: '#/components/responses/Problem'}
        '503':
          $ref: '#/components/responses/Unavailable'
          description: 'Past --max-connections or --max-connections-per-client, with Retry-After (an open WebSocket keeps its place under the caps until it closes)'
  /api/v1/stream:
    get:
      x-required-role: none
      summary: Live telemetry WebSocket for browsers and scripts (?ticket=, see api/asyncapi.yaml)
      security: []
      parameters: [{name: ticket, in: query, required: true, schema: {type: string}}]
      responses:
        '101': {description: Switching protocols (an unknown or used ticket closes the socket with a reason)}
        '426': {$ref: '#/components/responses/Problem'}
        '503':
          $ref: '#/components/responses/Unavailable'
          description: 'Past the connection caps, with Retry-After (as for the agents WebSocket)'
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
  /api/v1/stream/tickets:
    post:
      x-required-role: viewer
      summary: A single-use ticket for the stream WebSocket, valid 30 s; viewer
      responses:
        '201':
          description: The ticket
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object, properties: {ticket: {type: string}, expires_in_s: {type: integer}, url: {type: string}}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/deployments:
    get:
      x-required-role: viewer
      summary: Deployments of controllers to benches, newest first
      parameters: [{name: bench_id, in: query, schema: {type: integer, minimum: 1}}, {$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/deployments/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One deployment with its validation report and status history
      responses:
        '200':
          description: The deployment
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/controllers/{id}/deploy:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Validate the controller on every model of its family (or family_id), then send it to the bench; operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [bench_id]
              properties:
                bench_id: {type: integer, minimum: 1, description: 'A bench that does not exist is 422; one without an agent connected 409'}
                family_id: {type: integer, minimum: 1}
      responses:
        '201':
          description: Sent to the agent (status pending until it acknowledges)
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422':
          description: >-
            Invalid input, or refused by validation (type .../problems/deploy-refused): names the
            failing model and margin, with the validation report as "validation"
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/problem+json:
              schema:
                allOf:
                  - {$ref: '#/components/schemas/Problem'}
                  - {type: object, properties: {validation: {type: object, description: 'as the 200 of POST /api/v1/controllers/{id}/validate'}}}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/controllers/{id}/validate:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: viewer
      summary: The pre-deploy checks as a dry run, on every model of the family (or the controller's own model's family); nothing is deployed; viewer
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                family_id: {type: integer, minimum: 1, description: A family that does not exist is 422}
      responses:
        '200':
          description: 'The validation report: passed, failure, minima, models [{id, name, rpm, ratio, stable, spectral_radius, gain_margin_db, phase_margin_deg, passed, reason}]'
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/campaigns:
    get:
      x-required-role: viewer
      summary: Campaigns (api/campaign.md), newest first
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Create a campaign; operator
      parameters:
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name]
              properties:
                name: {type: string, minLength: 1, maxLength: 200}
                config: {type: object, description: kept as given (at most 16 KiB serialised; larger is 422)}
      responses:
        '201':
          description: The campaign
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}, Idempotent-Replayed: {$ref: '#/components/headers/Idempotent-Replayed'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/campaigns/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One campaign with its recorded steps
      responses:
        '200':
          description: The campaign
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/campaigns/{id}/steps/{key}:
    parameters:
      - {$ref: '#/components/parameters/id'}
      - {name: key, in: path, required: true, schema: {type: string, pattern: '^[a-z0-9_.:-]{1,64}$'}}
    put:
      x-required-role: operator
      summary: Record a step of the campaign (started, done or failed, with its result ids); operator
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [status]
              properties:
                status: {type: string, enum: [started, done, failed]}
                result: {type: object, description: at most 64 KiB}
      responses:
        '200':
          description: The recorded step
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/campaigns/{id}/report:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: The report the last compare job built (api/campaign.md); 404 until one has
      responses:
        '200':
          description: The report
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {type: object}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/experiments:
    get:
      x-required-role: viewer
      summary: List experiments, optionally filtered (the filters combine with AND)
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: bench_id, in: query, schema: {type: integer, minimum: 1}}
        - {name: kind, in: query, schema: {type: string, enum: [import, prbs, step, open_loop]}}
        - {name: status, in: query, schema: {type: string, enum: [pending, running, complete, failed, stopped]}}
        - {name: rpm_min, in: query, description: Inclusive, schema: {type: number}}
        - {name: rpm_max, in: query, description: Inclusive; below rpm_min is 422, schema: {type: number}}
        - {name: created_after, in: query, description: 'ISO 8601 UTC date (2026-12-25) or time (2026-12-25T08:30:00Z); created at or after it', schema: {type: string}}
        - {name: created_before, in: query, description: 'ISO 8601 UTC date or time; created before it (a date: before that day)', schema: {type: string}}
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Import an experiment CSV (design.md section 3)
      parameters:
        - {name: name, in: query, schema: {type: string, maxLength: 200}}
        - {name: bench_id, in: query, description: A bench that does not exist is 422, schema: {type: integer, minimum: 1}}
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          text/csv:
            schema: {type: string, description: '"# key: value" metadata lines, header t,r,u,y[,y_t], one row per tick'}
      responses:
        '201':
          description: Imported
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}, Idempotent-Replayed: {$ref: '#/components/headers/Idempotent-Replayed'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Experiment'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/experiments/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One experiment (without samples)
      responses:
        '200':
          description: The experiment
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Experiment'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: operator
      summary: Remove an experiment no model was identified from
      responses:
        '204':
          description: Removed
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/experiments/{id}/samples:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: The samples as JSON arrays
      responses:
        '200':
          description: Samples
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                properties:
                  experiment_id: {type: integer}
                  input_period_s: {type: number}
                  metadata: {type: object}
                  t: {type: array, items: {type: number}}
                  r: {type: array, items: {type: number}}
                  u: {type: array, items: {type: number}}
                  y_time: {type: array, items: {type: number}}
                  y: {type: array, items: {type: number}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/experiments/{id}/samples.csv:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: The samples as an experiment CSV
      responses:
        '200':
          description: Experiment CSV
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {text/csv: {schema: {type: string}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/models:
    get:
      x-required-role: viewer
      summary: List models
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: family_id, in: query, schema: {type: integer, minimum: 1}}
        - {name: experiment_id, in: query, schema: {type: integer, minimum: 1}}
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Enter a model by hand (validated Model JSON)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [model]
              properties:
                name: {type: string, maxLength: 200}
                kind: {type: string, enum: [open, closed], default: open}
                family_id: {type: integer, minimum: 1, description: A family that does not exist is 422}
                operating_point: {$ref: '#/components/schemas/OperatingPointInput'}
                model: {$ref: '#/components/schemas/ModelJson'}
      responses:
        '201':
          description: Created
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Model'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/models/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One model - the Model JSON of design.md section 3 plus id and its row fields
      responses:
        '200':
          description: The model
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Model'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: operator
      summary: Remove a model that no family or controller uses
      responses:
        '204':
          description: Removed
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/models/{id}/bode:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: Bode magnitude (dB) and unwrapped phase (deg) of one model
      description: >-
        The stored model as it is (an identified model is discrete, at its output period), or
        with domain=continuous its continuous form (the "continuous" member of an identified
        model, else the d2c of a discrete one), as a design job's params.domain chooses it.
      parameters:
        - {name: f_lo_hz, in: query, schema: {type: number, exclusiveMinimum: 0, default: 0.1}}
        - {name: f_hi_hz, in: query, description: 'Above f_lo_hz, and at most the Nyquist frequency of a discrete model (422)', schema: {type: number, default: 50}}
        - {name: points, in: query, schema: {type: integer, minimum: 2, maximum: 5000, default: 200}}
        - {name: domain, in: query, schema: {type: string, enum: [discrete, continuous]}}
      responses:
        '200':
          description: Bode data
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                properties:
                  model_id: {type: integer}
                  domain: {type: string, enum: [discrete, continuous]}
                  operating_point: {$ref: '#/components/schemas/OperatingPoint'}
                  frequencies_hz: {type: array, items: {type: number}}
                  magnitude_db: {type: array, items: {type: number}}
                  phase_deg: {type: array, items: {type: number}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/models/{id}/validation:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: The model in an experiment's closed loop against the measured output (paper Figs. 11-12)
      description: >-
        Runs the model's continuous form in the experiment's own loop: the P controller of gain kp
        on the held measurement, the experiment's reference (from its first tick, at rest) and its
        measurement instants. The output operating point is fitted as the mean difference after
        settle_s, and nrmse = ||y_measured - y_model|| / ||y_measured - mean|| over those instants.
      parameters:
        - {name: experiment_id, in: query, schema: {type: integer, minimum: 1}, description: 'default: the experiment the model was identified from'}
        - {name: kp, in: query, schema: {type: number}, description: "default: the experiment's kp metadata"}
        - {name: settle_s, in: query, schema: {type: number, minimum: 0, default: 2}, description: 'instants before it are not compared'}
        - {name: reference_nominal, in: query, schema: {type: number}, description: "the reference the loop rested at before the record; default the experiment's nominal_deg metadata, else its first reference"}
      responses:
        '200':
          description: The simulated and measured outputs at the measurement instants
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                required: [model_id, experiment_id, kp, nrmse, y_time, y_measured, y_model]
                properties:
                  model_id: {type: integer}
                  experiment_id: {type: integer}
                  kp: {type: number}
                  settle_s: {type: number}
                  reference_nominal: {type: number, description: 'the reference at rest used'}
                  output_offset: {type: number, description: 'the fitted output operating point (deg)'}
                  nrmse: {type: number}
                  compared: {type: integer}
                  y_time: {type: array, items: {type: number}}
                  r: {type: array, items: {type: number}}
                  y_measured: {type: array, items: {type: number}}
                  y_model: {type: array, items: {type: number}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/families:
    get:
      x-required-role: viewer
      summary: List model families
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Create a family
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name]
              properties:
                name: {type: string, minLength: 1, maxLength: 200, description: Unique among families (409)}
                description: {type: string, maxLength: 2000}
      responses:
        '201':
          description: Created
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/families/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One family with its models and operating points
      responses:
        '200':
          description: The family
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: operator
      summary: Remove an empty family
      responses:
        '204':
          description: Removed
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/families/{id}/models:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Add a model to the family
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/ModelRef'}
      responses:
        '200':
          description: The family
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/families/{id}/models/{model_id}:
    parameters:
      - {$ref: '#/components/parameters/id'}
      - {name: model_id, in: path, required: true, schema: {type: integer, minimum: 1}}
    delete:
      x-required-role: operator
      summary: Take a (non-nominal) model out of the family
      responses:
        '200':
          description: The family
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/families/{id}/nominal:
    parameters: [{$ref: '#/components/parameters/id'}]
    put:
      x-required-role: operator
      summary: Choose the nominal model (one of the family's)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/ModelRef'}
      responses:
        '200':
          description: The family
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/families/{id}/bode:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: Bode magnitude (dB) and unwrapped phase (deg) of every model of the family
      parameters:
        - {name: f_lo_hz, in: query, schema: {type: number, exclusiveMinimum: 0, default: 0.1}}
        - {name: f_hi_hz, in: query, description: 'Above f_lo_hz, and at most the Nyquist frequency of every discrete model (422)', schema: {type: number, default: 50}}
        - {name: points, in: query, schema: {type: integer, minimum: 2, maximum: 5000, default: 200}}
      responses:
        '200':
          description: Bode data
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content:
            application/json:
              schema:
                type: object
                properties:
                  family_id: {type: integer}
                  nominal_model_id: {type: [integer, 'null']}
                  frequencies_hz: {type: array, items: {type: number}}
                  models:
                    type: array
                    items:
                      type: object
                      properties:
                        model_id: {type: integer}
                        magnitude_db: {type: array, items: {type: number}}
                        phase_deg: {type: array, items: {type: number}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/controllers:
    get:
      x-required-role: viewer
      summary: List controllers
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: model_id, in: query, schema: {type: integer, minimum: 1}}
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Enter a controller by hand (exactly one of transfer_function, state_space, controller)
      description: |
        Input e = r - y (deg), output the actuator command (V) relative to the operating point.
        A continuous controller is discretised (Tustin) at ts. With model_id the closed loop with
        that model must be stable (422 otherwise).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                name: {type: string, maxLength: 200}
                model_id: {type: integer, minimum: 1, description: A model that does not exist is 422}
                ts: {type: number, exclusiveMinimum: 0, default: 0.005}
                limits: {$ref: '#/components/schemas/Limits'}
                transfer_function:
                  type: object
                  additionalProperties: false
                  required: [num, den]
                  properties:
                    num: {type: array, items: {type: number}}
                    den: {type: array, items: {type: number}}
                    ts: {type: number, minimum: 0, default: 0, description: 0 for a continuous transfer function}
                state_space: {$ref: '#/components/schemas/ModelJson'}
                controller: {$ref: '#/components/schemas/ControllerJson'}
      responses:
        '201':
          description: Created
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Controller'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/controllers/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One controller - the Controller JSON of design.md section 3 plus id
      responses:
        '200':
          description: The controller
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Controller'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
    delete:
      x-required-role: operator
      summary: Remove a controller without deployments
      responses:
        '204':
          description: Removed
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

  /api/v1/jobs:
    get:
      x-required-role: viewer
      summary: List jobs
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: status, in: query, schema: {type: string, enum: [queued, running, succeeded, failed, cancelled]}}
        - {name: kind, in: query, schema: {type: string, enum: [identify, design, analyze, compare]}}
      responses:
        '200': {$ref: '#/components/responses/List'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '503': {$ref: '#/components/responses/Unavailable'}
    post:
      x-required-role: operator
      summary: Submit a job (identify, design, analyze or compare); it runs on a worker
      parameters:
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/JobRequest'}
      responses:
        '202':
          description: Queued
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}, Idempotent-Replayed: {$ref: '#/components/headers/Idempotent-Replayed'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/PayloadTooLarge'}
        '415': {$ref: '#/components/responses/UnsupportedMediaType'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/jobs/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      x-required-role: viewer
      summary: One job with status, progress, result links and error
      responses:
        '200':
          description: The job
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/jobs/{id}/cancel:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Cancel a queued or running job
      description: >-
        A queued job is cancelled at once. A running one stops at its executor's next check (between
        its phases and at every progress update); its result is discarded and its status becomes
        cancelled.
      responses:
        '200':
          description: The job
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}
  /api/v1/jobs/{id}/rerun:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      x-required-role: operator
      summary: Queue a new job with the same request (e.g. one a crash marked failed)
      responses:
        '202':
          description: Queued
          headers: {X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}, Location: {$ref: '#/components/headers/Location'}}
          content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Unavailable'}

components:
  securitySchemes:
    bearer: {type: http, scheme: bearer}
  parameters:
    id: {name: id, in: path, required: true, schema: {type: integer, minimum: 1}}
    limit: {name: limit, in: query, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
    offset: {name: offset, in: query, schema: {type: integer, minimum: 0, default: 0}}
    idempotency_key:
      name: Idempotency-Key
      in: header
      description: >-
        Makes a retried POST safe: a retry with the same key (from the same token, on the same
        route) gets the first answer again, with Idempotent-Replayed true, instead of creating a
        second resource. 409 with Retry-After while the first request runs; 422 when the key was
        used for a different request (query, Content-Type or body). Only successful answers are
        kept (24 h); a request that failed frees its key. 1-255 visible ASCII characters.
      schema: {type: string, minLength: 1, maxLength: 255}
  headers:
    X-Request-Id:
      description: >-
        The request's own X-Request-Id when it is 1..128 characters of [A-Za-z0-9._:-], else one
        the server made; a problem body repeats it as request_id, and the server's log line for
        the request names it.
      schema: {type: string, pattern: '^[A-Za-z0-9._:-]{1,128}$'}
    Retry-After:
      description: Seconds to wait before retrying
      schema: {type: integer, minimum: 0}
    Location:
      description: The created (or, for a job, the queued) resource
      schema: {type: string, format: uri-reference}
    Idempotent-Replayed:
      description: true when this is the stored answer to an earlier request with the same Idempotency-Key
      schema: {type: string, enum: ['true']}
  responses:
    Problem:
      description: An error (RFC 9457); "field" names the offending input
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: No token, a malformed Authorization header, or an unknown or revoked token
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
        WWW-Authenticate: {description: 'Bearer realm="vvtlab"', schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Forbidden:
      description: The token's role is below the one the route needs (x-required-role)
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    PayloadTooLarge:
      description: >-
        The body exceeds the route's limit (1 MiB for JSON, --max-body-mb for a CSV import),
        refused from its Content-Length before it is read when there is one
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    UnsupportedMediaType:
      description: The body's Content-Type is not the one the route reads
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
        Accept-Post: {description: The media type the route reads, schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unavailable:
      description: >-
        Past --max-connections or --max-connections-per-client, or the database file is locked by
        another connection (nothing was written); retry after Retry-After seconds
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
        Retry-After: {$ref: '#/components/headers/Retry-After'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    List:
      description: One page of items
      headers:
        X-Request-Id: {$ref: '#/components/headers/X-Request-Id'}
      content:
        application/json:
          schema:
            type: object
            required: [items, total, limit, offset, next]
            properties:
              items: {type: array, items: {type: object}}
              total: {type: integer, minimum: 0}
              limit: {type: integer, minimum: 1, maximum: 1000}
              offset: {type: integer, minimum: 0}
              next: {type: [string, 'null'], description: The URL of the next page; null on the last}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail, instance]
      properties:
        type: {type: string, description: 'https://vvtlab.dev/problems/<slug>'}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
        instance: {type: string}
        field: {type: string, description: The offending input (body member path, query parameter, header, CSV line)}
        request_id: {type: string, description: The X-Request-Id of the request (also in the response header and the server log)}
    Health:
      type: object
      properties:
        status: {type: string, enum: [ok, degraded]}
        database: {type: string}
        schema_version: {type: integer}
        version: {type: string}
        jobs: {type: object, properties: {queued: {type: integer}, running: {type: integer}}}
    OperatingPoint:
      type: object
      additionalProperties: false
      properties:
        rpm: {type: [number, 'null']}
        oil_psi: {type: [number, 'null']}
        oil_temp_c: {type: [number, 'null']}
    OperatingPointInput:
      type: object
      additionalProperties: false
      description: >-
        Benches: rpm and oil_psi must not be negative; a simulated bench's POST operating-point
        takes rpm 600..3000, oil_psi 30..80, oil_temp_c -20..150 (422 otherwise)
      properties:
        rpm: {type: number}
        oil_psi: {type: number}
        oil_temp_c: {type: number}
    Limits:
      type: object
      additionalProperties: false
      required: [u_min, u_max]
      properties:
        u_min: {type: number}
        u_max: {type: number}
    Token:
      type: object
      properties:
        id: {type: integer}
        name: {type: string}
        role: {type: string, enum: [viewer, operator, admin]}
        created_at: {type: string}
        revoked_at: {type: [string, 'null']}
        token: {type: string, description: The secret; only in the response to POST}
    Bench:
      type: object
      properties:
        id: {type: integer}
        name: {type: string}
        description: {type: string}
        driver: {type: string}
        status: {type: string, enum: [offline, online, busy]}
        operating_point: {$ref: '#/components/schemas/OperatingPoint'}
        last_seen_at: {type: [string, 'null']}
        created_at: {type: string}
        live: {type: object, description: What its connected agent reports (GET only)}
        agent_token: {type: string, description: 'Only in the responses to POST /api/v1/benches and POST /api/v1/benches/{id}/token'}
    Experiment:
      type: object
      properties:
        id: {type: integer}
        bench_id: {type: [integer, 'null']}
        kind: {type: string, enum: [import, prbs, step, open_loop]}
        name: {type: string}
        status: {type: string, enum: [pending, running, complete, failed, stopped]}
        error: {type: [string, 'null'], description: why a commanded experiment failed or stopped}
        agent_checksum: {type: [string, 'null'], description: the agent's checksum of what it recorded (the server compares it with what it stored)}
        input_period_s: {type: number}
        kp: {type: [number, 'null']}
        operating_point: {$ref: '#/components/schemas/OperatingPoint'}
        metadata: {type: object}
        config: {type: object}
        tick_count: {type: integer}
        measurement_count: {type: integer}
        duration_s: {type: number}
        created_at: {type: string}
        started_at: {type: [string, 'null']}
        finished_at: {type: [string, 'null']}
        links: {type: object, properties: {samples_csv: {type: string}, samples_json: {type: string}}}
    ModelJson:
      type: object
      description: Model JSON of design.md section 3
      properties:
        domain: {type: string, enum: [discrete, continuous]}
        ts: {type: number}
        a: {type: array, items: {type: array, items: {type: number}}}
        b: {type: array, items: {type: array, items: {type: number}}}
        c: {type: array, items: {type: array, items: {type: number}}}
        d: {type: array, items: {type: array, items: {type: number}}}
        tf: {type: object, properties: {num: {type: array, items: {type: number}}, den: {type: array, items: {type: number}}}}
    Model:
      allOf:
        - {$ref: '#/components/schemas/ModelJson'}
        - type: object
          properties:
            id: {type: integer}
            name: {type: string}
            kind: {type: string, enum: [open, closed]}
            source: {type: string, enum: [identified, entered]}
            experiment_id: {type: [integer, 'null']}
            family_id: {type: [integer, 'null']}
            job_id: {type: [integer, 'null'], description: The identify job that made it (null for an entered model)}
            operating_point: {$ref: '#/components/schemas/OperatingPoint'}
            created_at: {type: string}
    ModelRef:
      type: object
      additionalProperties: false
      required: [model_id]
      properties:
        model_id: {type: integer, minimum: 1}
    Family:
      type: object
      properties:
        id: {type: integer}
        name: {type: string}
        description: {type: string}
        nominal_model_id: {type: [integer, 'null']}
        created_at: {type: string}
        models:
          type: array
          items:
            type: object
            properties:
              id: {type: integer}
              name: {type: string}
              operating_point: {$ref: '#/components/schemas/OperatingPoint'}
        links: {type: object, properties: {bode: {type: string}}}
    ControllerJson:
      type: object
      description: Controller JSON of design.md section 3
      required: [kind, discrete]
      properties:
        kind: {type: string, enum: [pi, occ, occ_integrator, occ_dual_input, manual]}
        continuous:
          description: The continuous design; null for a controller that only has its discrete form
          oneOf:
            - {type: 'null'}
            - {$ref: '#/components/schemas/ModelJson'}
        discrete: {$ref: '#/components/schemas/ModelJson'}
        design: {$ref: '#/components/schemas/DesignInfo'}
        limits: {$ref: '#/components/schemas/Limits'}
    DesignInfo:
      type: object
      description: How the controller was obtained (covariances of the design model)
      properties:
        variant: {type: string, enum: [single, integrator, dual_input, pi, manual]}
        domain: {type: string, enum: [continuous, discrete, '']}
        method: {type: string, enum: [iteration, bracketing, fixed_q, ''], description: 'empty for PI / manual'}
        verdict: {type: string, enum: [converged, inactive_constraint, fixed_q, given]}
        verdict_detail: {type: string, description: 'The verdict in words; for inactive_constraint, that no control is needed on that output at that bound'}
        alpha: {type: number}
        update: {type: string, enum: [fixed, secant], description: 'present when an OCC iteration ran'}
        r: {type: array}
        wp: {type: array}
        v: {type: array}
        ybar: {type: [array, 'null']}
        q: {type: array}
        y: {type: array}
        u: {type: array}
        cost: {type: number}
        iterations: {type: array, items: {type: object, properties: {q: {type: array}, y: {type: array}, u: {type: array}}}}
        closed_loop_poles: {type: array, items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}}
        diagnostics:
          type: object
          description: >-
            The accuracy of the final LQG design as its driver checked it: relative residuals of the
            Riccati and closed-loop covariance equations (a design above 1e-8 is refused as
            inaccurate_solution) and the Riccati condition estimates
          properties:
            control_riccati_residual: {type: number}
            filter_riccati_residual: {type: number}
            covariance_residual: {type: number}
            control_riccati_condition: {type: number}
            filter_riccati_condition: {type: number}
        continuous_absent_reason: {type: string, description: 'Present when a discrete design has no continuous equivalent (continuous is then null), and why'}
    Controller:
      allOf:
        - {$ref: '#/components/schemas/ControllerJson'}
        - type: object
          properties:
            id: {type: integer}
            name: {type: string}
            source: {type: string, enum: [designed, entered]}
            model_id: {type: [integer, 'null']}
            job_id: {type: [integer, 'null'], description: The design job that made it (null for an entered controller)}
            created_at: {type: string}
    JobRequest:
      type: object
      additionalProperties: false
      required: [kind]
      description: |
        identify: experiment_id, optional family_id and name; params as vvtctl identify: markov,
        order (integer or "auto"), method (indirect|direct), kp (default the CSV's "# kp:"),
        remove_mode_hz, covariance (markov: R_i from the Markov parameters, the default; data: plus the
        residual's resonance, so 4th-order models carry the engine-cycle mode), refine (oe, the default:
        closed-loop output-error refinement of the cover's plant, reported in the body's "refinement";
        none: the cover's model), uncertainty (boolean, default false; needs refine oe: the body's
        "uncertainty" {level, method, bode {f_hz, mag, mag_lo, mag_hi, phase_deg, phase_lo_deg,
        phase_hi_deg}, parameter_names, parameters, parameter_covariance}, magnitudes in deg/V on
        100 log-spaced points 0.1-20 Hz), and further reference_nominal, settle_s, impulse_length, max_auto_order,
        drift. Result {"model_id"}; the model body is the identification JSON.
        design: model_id, optional name; params as vvtctl design: variant (single|integrator|
        dual_input|pi; occ, occ_integrator, occ_dual_input also accepted), wp, v, r (1 or 2
        entries), ybar or q, bench_ts, alpha, update
        (secant, the default, or fixed: the paper's q <- q (Y/Ybar)^alpha), max_iterations, limits {u_min, u_max}, kp and ki
        (pi), domain (continuous, the default: the model's continuous form, the paper's design,
        discretised by Tustin at bench_ts; discrete: the stored model as is, the direct discrete
        design). Result {"controller_id"}.
        analyze: model_id, controller_id; params as vvtctl analyze: step, duration, band, sampled,
        ratio, quant, u0, umin, umax, and trajectory (boolean, default false: with it,
        analysis.step and analysis.sampled carry "trajectory" {t, r, y, u, stride}, every
        stride-th sample of the simulated step, at most 1,000 plus the last, for plots). Result
        {"model_id", "controller_id", "analysis": the vvtctl analyze JSON}. With sampled, analysis.sampled.loop is the loop measured every tick and
        analysis.sampled.multirate {ratio, period_s, spectral_radius, stable} the bench loop with
        the measurement held for ratio ticks (stable iff the spectral radius of its transition
        over one measurement period is below 1).
        compare: campaign_id; params settling_band_deg (default 1), effort_window_s (default 3).
        Builds the campaign's report (api/campaign.md) from its recorded steps and stores it;
        result {"campaign_id", "rows", "report": its URL}.
      properties:
        kind: {type: string, enum: [identify, design, analyze, compare]}
        campaign_id: {type: integer, minimum: 1}
        experiment_id: {type: integer, minimum: 1}
        model_id: {type: integer, minimum: 1}
        controller_id: {type: integer, minimum: 1}
        family_id: {type: integer, minimum: 1}
        name: {type: string, maxLength: 200, description: 'identify, design: the name of what the job makes'}
        params: {type: object}
        time_limit_s:
          type: integer
          minimum: 1
          maximum: 86400
          description: >-
            The job stops at its first check past this many seconds from its start and fails
            naming the limit (default: the server's --job-time-limit-s, 600).
      allOf:
        - if: {properties: {kind: {const: identify}}}
          then: {required: [experiment_id], properties: {model_id: false, controller_id: false, campaign_id: false}}
        - if: {properties: {kind: {const: design}}}
          then: {required: [model_id], properties: {experiment_id: false, family_id: false, controller_id: false, campaign_id: false}}
        - if: {properties: {kind: {const: analyze}}}
          then: {required: [model_id, controller_id], properties: {experiment_id: false, family_id: false, name: false, campaign_id: false}}
        - if: {properties: {kind: {const: compare}}}
          then: {required: [campaign_id], properties: {experiment_id: false, family_id: false, model_id: false, controller_id: false, name: false}}
    Job:
      type: object
      properties:
        id: {type: integer}
        kind: {type: string, enum: [identify, design, analyze, compare]}
        status: {type: string, enum: [queued, running, succeeded, failed, cancelled]}
        progress: {type: number, minimum: 0, maximum: 1}
        request: {$ref: '#/components/schemas/JobRequest'}
        result:
          description: null until the job has succeeded; then what its kind made
          oneOf:
            - {type: 'null'}
            - {$ref: '#/components/schemas/IdentifyResult'}
            - {$ref: '#/components/schemas/DesignResult'}
            - {$ref: '#/components/schemas/AnalyzeResult'}
            - {$ref: '#/components/schemas/CompareResult'}
        error: {type: [string, 'null']}
        error_code:
          type: [string, 'null']
          enum: [invalid_input, data, numerical, inaccurate_solution, infeasible, internal, null]
          description: >-
            Why a failed job failed (null unless failed): inaccurate_solution when a Riccati or
            Lyapunov residual is above its acceptance limit, infeasible when an OCC bound is below
            the achievable variance
        rerun_of: {type: [integer, 'null']}
        created_at: {type: string}
        started_at: {type: [string, 'null']}
        finished_at: {type: [string, 'null']}
        cancel_requested: {type: boolean}
        links:
          type: object
          required: [self]
          properties:
            self: {type: string, description: '/api/v1/jobs/{id}'}
            model: {type: string, description: 'the model the result names (identify, analyze)'}
            controller: {type: string, description: 'the controller the result names (design, analyze)'}
    IdentifyResult:
      type: object
      additionalProperties: false
      required: [model_id]
      properties:
        model_id: {type: integer, description: The identified model (source identified)}
    DesignResult:
      type: object
      additionalProperties: false
      required: [controller_id]
      properties:
        controller_id: {type: integer, description: The designed controller (source designed)}
    AnalyzeResult:
      type: object
      additionalProperties: false
      required: [model_id, controller_id, analysis]
      properties:
        model_id: {type: integer}
        controller_id: {type: integer}
        analysis: {$ref: '#/components/schemas/LoopReport'}
    CompareResult:
      type: object
      additionalProperties: false
      required: [campaign_id, rows, report]
      properties:
        campaign_id: {type: integer}
        rows: {type: integer, minimum: 0, description: Rows of the report's table3}
        report: {type: string, description: 'The report''s URL, /api/v1/campaigns/{id}/report'}
    LoopReport:
      type: object
      description: >-
        The loop-analysis report of vvtctl analyze (api/include/vvt/api/loop_report.hpp): the
        linear loop in the model's own domain, its step response (null for an unstable loop), and
        with params.sampled the bench loop (executor every tick, measurement held for ratio ticks
        and quantised, actuator limits).
      required: [domain, loop, step]
      properties:
        domain: {type: string, enum: [discrete, continuous]}
        loop: {$ref: '#/components/schemas/LoopAnalysis'}
        step:
          oneOf:
            - {type: 'null'}
            - type: object
              required: [amplitude_deg, duration_s, dt_s, metrics]
              properties:
                amplitude_deg: {type: number}
                duration_s: {type: number}
                dt_s: {type: number}
                metrics: {$ref: '#/components/schemas/StepMetrics'}
        sampled:
          type: object
          description: Only with params.sampled
          required: [ts_s, ratio, quant_deg, u0, limits, loop, multirate, metrics]
          properties:
            ts_s: {type: number}
            ratio: {type: integer, minimum: 1}
            quant_deg: {type: number, minimum: 0}
            u0: {type: number}
            limits: {$ref: '#/components/schemas/Limits'}
            loop: {$ref: '#/components/schemas/LoopAnalysis'}
            multirate:
              type: object
              description: >-
                The loop with the measurement held for ratio ticks: stable iff the spectral radius
                of its transition over one measurement period is below 1
              required: [ratio, period_s, spectral_radius, stable]
              properties:
                ratio: {type: integer, minimum: 1}
                period_s: {type: number}
                spectral_radius: {type: number, minimum: 0}
                stable: {type: boolean}
            metrics: {$ref: '#/components/schemas/StepMetrics'}
    LoopAnalysis:
      type: object
      description: Margins are null where the loop has no such crossover
      required: [stable, closed_loop_poles]
      properties:
        stable: {type: boolean}
        closed_loop_poles:
          type: array
          description: '[real, imaginary] pairs'
          items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        gain_margin: {type: [number, 'null']}
        gain_margin_db: {type: [number, 'null']}
        phase_crossover_rad_s: {type: [number, 'null']}
        lower_gain_margin: {type: number}
        phase_margin_deg: {type: [number, 'null']}
        gain_crossover_rad_s: {type: [number, 'null']}
        delay_margin_s: {type: [number, 'null']}
        margins_absent_reason: {type: string, description: 'Present when the margins are null because the loop gain is numerically zero (|L| < 1e-10 on the whole grid): the controller does not act on the plant'}
    StepMetrics:
      type: object
      description: Step-response metrics; "definitions" explains each one in words
      properties:
        overshoot_deg: {type: number}
        overshoot_percent: {type: number}
        rise_time_10_90_s: {type: [number, 'null']}
        t10_s: {type: [number, 'null']}
        t90_s: {type: [number, 'null']}
        settling_time_s: {type: [number, 'null']}
        settled: {type: boolean}
        settling_band_deg: {type: number}
        final_value_deg: {type: number}
        peak_deg: {type: number}
        effort:
          type: object
          properties:
            window_s: {type: number}
            u_ss: {type: number}
            e_abs: {type: number}
            e_sq: {type: number}
            u_rms: {type: number}
            u_dev_rms: {type: number}
            u_peak: {type: number}
            total_variation: {type: number}
            int_abs_u: {type: number}
            int_sq_u: {type: number}
        definitions: {type: object, additionalProperties: {type: string}}
