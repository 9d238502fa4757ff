openapi: 3.0.3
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
servers:
  - url: /
security:
  - bearer: []
paths:
  /api/v1/health:
    get:
      summary: Liveness, database state and schema (migration) version
      security: []
      responses:
        '200': {description: Healthy, content: {application/json: {schema: {$ref: '#/components/schemas/Health'}}}}
        '503': {description: Database unavailable, content: {application/json: {schema: {$ref: '#/components/schemas/Health'}}}}
  /metrics:
    get:
      summary: Prometheus metrics (requests by route and status, latency, jobs, database size)
      security: []
      responses:
        '200': {description: Prometheus text exposition format, content: {text/plain: {schema: {type: string}}}}
  /api/v1/openapi.yaml:
    get:
      summary: This document
      security: []
      responses:
        '200': {description: OpenAPI 3 YAML, content: {application/yaml: {schema: {type: string}}}}

  /api/v1/whoami:
    get:
      summary: The caller's token (id, name, role), so that a UI can show what the role allows
      responses:
        '200': {description: The principal, content: {application/json: {schema: {type: object, properties: {token_id: {type: integer}, name: {type: string}, role: {type: string, enum: [viewer, operator, admin]}}}}}}
        '401': {$ref: '#/components/responses/Problem'}
  /api/v1/tokens:
    get:
      summary: List tokens (never their secrets); admin
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
    post:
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
                name: {type: string, maxLength: 100}
                role: {type: string, enum: [viewer, operator, admin]}
      responses:
        '201': {description: Created, content: {application/json: {schema: {$ref: '#/components/schemas/Token'}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/tokens/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One token; admin
      responses:
        '200': {description: The token, content: {application/json: {schema: {$ref: '#/components/schemas/Token'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Revoke a token; admin
      responses:
        '204': {description: Revoked}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}

  /api/v1/benches:
    get:
      summary: List benches (agents) with their status
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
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
                name: {type: string, maxLength: 100}
                driver: {type: string, enum: [sim, udp, replay, real], default: sim}
                description: {type: string}
                operating_point: {$ref: '#/components/schemas/OperatingPoint'}
      responses:
        '201': {description: Created, content: {application/json: {schema: {$ref: '#/components/schemas/Bench'}}}}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/benches/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One bench
      responses:
        '200': {description: The bench, content: {application/json: {schema: {$ref: '#/components/schemas/Bench'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Remove a bench without experiments or deployments; admin
      responses:
        '204': {description: Removed}
        '409': {$ref: '#/components/responses/Problem'}

  /api/v1/benches/{id}/token:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Issue a new agent token for the bench (shown once); the old one stops authenticating; admin
      responses:
        '200': {description: The bench with its new agent_token, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
  /api/v1/benches/{id}/experiments:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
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
        '201': {description: Started (status running), headers: {Location: {schema: {type: string}}}, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/benches/{id}/stop:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Stop what runs on the bench; operator
      responses:
        '202': {description: Sent to the agent, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/benches/{id}/operating-point:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Move a simulated bench's operating point; operator
      requestBody:
        required: true
        content: {application/json: {schema: {$ref: '#/components/schemas/OperatingPoint'}}}
      responses:
        '202': {description: Sent to the agent, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/benches/{id}/faults:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: Faults the bench's agent reported (fallback to the baseline PI), newest first
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
        '404': {$ref: '#/components/responses/Problem'}
  /api/v1/agents/connect:
    get:
      summary: The bench agents' WebSocket (api/asyncapi.yaml); authenticated by the bench's agent token
      security: []
      responses:
        '101': {description: Switching protocols}
        '426': {$ref: '#/components/responses/Problem'}
        '503': {description: 'Past --max-connections or --max-connections-per-client, with Retry-After (an open WebSocket keeps its place under the caps until it closes)'}
  /api/v1/stream:
    get:
      summary: Live telemetry WebSocket for browsers and scripts (?ticket=, see api/asyncapi.yaml)
      security: []
      parameters: [{name: ticket, in: query, required: true, schema: {type: string}}]
      responses:
        '101': {description: Switching protocols}
        '426': {$ref: '#/components/responses/Problem'}
        '503': {description: 'Past the connection caps, with Retry-After (as for the agents WebSocket)'}
  /api/v1/stream/tickets:
    post:
      summary: A single-use ticket for the stream WebSocket, valid 30 s; viewer
      responses:
        '201': {description: The ticket, content: {application/json: {schema: {type: object, properties: {ticket: {type: string}, expires_in_s: {type: integer}, url: {type: string}}}}}}
  /api/v1/deployments:
    get:
      summary: Deployments of controllers to benches, newest first
      parameters: [{name: bench_id, in: query, schema: {type: integer}}, {$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
  /api/v1/deployments/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One deployment with its validation report and status history
      responses:
        '200': {description: The deployment, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
  /api/v1/controllers/{id}/deploy:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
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
                bench_id: {type: integer}
                family_id: {type: integer}
      responses:
        '201': {description: Sent to the agent (status pending until it acknowledges), headers: {Location: {schema: {type: string}}}, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {description: Refused by validation; names the failing model and margin, content: {application/problem+json: {schema: {type: object}}}}
  /api/v1/controllers/{id}/validate:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: The pre-deploy checks as a dry run, on every model of the family (or the controller's own model's family); nothing is deployed; viewer
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                family_id: {type: integer}
      responses:
        '200': {description: 'The validation report: passed, failure, minima, models [{id, name, rpm, ratio, stable, spectral_radius, gain_margin_db, phase_margin_deg, passed, reason}]', content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/campaigns:
    get:
      summary: Campaigns (api/campaign.md), newest first
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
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
                name: {type: string, maxLength: 200}
                config: {type: object, description: kept as given (at most 16 KiB)}
      responses:
        '201': {description: The campaign, headers: {Location: {schema: {type: string}}}, content: {application/json: {schema: {type: object}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/campaigns/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One campaign with its recorded steps
      responses:
        '200': {description: The campaign, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}
  /api/v1/campaigns/{id}/steps/{key}:
    parameters:
      - {$ref: '#/components/parameters/id'}
      - {name: key, in: path, required: true, schema: {type: string, pattern: '^[a-z0-9_.:-]{1,64}$'}}
    put:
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
        '200': {description: The recorded step, content: {application/json: {schema: {type: object}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/campaigns/{id}/report:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: The report the last compare job built (api/campaign.md); 404 until one has
      responses:
        '200': {description: The report, content: {application/json: {schema: {type: object}}}}
        '404': {$ref: '#/components/responses/Problem'}

  /api/v1/experiments:
    get:
      summary: List experiments
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: bench_id, in: query, schema: {type: integer, minimum: 1}}
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
      summary: Import an experiment CSV (design.md section 3)
      parameters:
        - {name: name, in: query, schema: {type: string, maxLength: 200}}
        - {name: bench_id, in: query, schema: {type: integer, minimum: 1}}
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          text/csv:
            schema: {type: string, description: '"# key: value" metadata lines, header t,r,u,y[,y_t], one row per tick'}
      responses:
        '201': {description: Imported, content: {application/json: {schema: {$ref: '#/components/schemas/Experiment'}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/experiments/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One experiment (without samples)
      responses:
        '200': {description: The experiment, content: {application/json: {schema: {$ref: '#/components/schemas/Experiment'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Remove an experiment no model was identified from
      responses:
        '204': {description: Removed}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/experiments/{id}/samples:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: The samples as JSON arrays
      responses:
        '200':
          description: Samples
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
  /api/v1/experiments/{id}/samples.csv:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: The samples as an experiment CSV
      responses:
        '200': {description: Experiment CSV, content: {text/csv: {schema: {type: string}}}}
        '404': {$ref: '#/components/responses/Problem'}

  /api/v1/models:
    get:
      summary: List models
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: family_id, in: query, schema: {type: integer, minimum: 1}}
        - {name: experiment_id, in: query, schema: {type: integer, minimum: 1}}
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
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
                name: {type: string}
                kind: {type: string, enum: [open, closed], default: open}
                family_id: {type: integer, minimum: 1}
                operating_point: {$ref: '#/components/schemas/OperatingPoint'}
                model: {$ref: '#/components/schemas/ModelJson'}
      responses:
        '201': {description: Created, content: {application/json: {schema: {$ref: '#/components/schemas/Model'}}}}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/models/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One model - the Model JSON of design.md section 3 plus id and its row fields
      responses:
        '200': {description: The model, content: {application/json: {schema: {$ref: '#/components/schemas/Model'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Remove a model that no family or controller uses
      responses:
        '204': {description: Removed}
        '409': {$ref: '#/components/responses/Problem'}

  /api/v1/families:
    get:
      summary: List model families
      parameters: [{$ref: '#/components/parameters/limit'}, {$ref: '#/components/parameters/offset'}]
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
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
                name: {type: string}
                description: {type: string}
      responses:
        '201': {description: Created, content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/families/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One family with its models and operating points
      responses:
        '200': {description: The family, content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Remove an empty family
      responses:
        '204': {description: Removed}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/families/{id}/models:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Add a model to the family
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/ModelRef'}
      responses:
        '200': {description: The family, content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}}
        '409': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/families/{id}/models/{model_id}:
    parameters:
      - {$ref: '#/components/parameters/id'}
      - {name: model_id, in: path, required: true, schema: {type: integer, minimum: 1}}
    delete:
      summary: Take a (non-nominal) model out of the family
      responses:
        '200': {description: The family, content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/families/{id}/nominal:
    parameters: [{$ref: '#/components/parameters/id'}]
    put:
      summary: Choose the nominal model (one of the family's)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/ModelRef'}
      responses:
        '200': {description: The family, content: {application/json: {schema: {$ref: '#/components/schemas/Family'}}}}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/families/{id}/bode:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: Bode magnitude (dB) and unwrapped phase (deg) of every model of the family
      parameters:
        - {name: f_lo_hz, in: query, schema: {type: number, default: 0.1}}
        - {name: f_hi_hz, in: query, schema: {type: number, default: 50}}
        - {name: points, in: query, schema: {type: integer, minimum: 2, maximum: 5000, default: 200}}
      responses:
        '200':
          description: Bode data
          content:
            application/json:
              schema:
                type: object
                properties:
                  family_id: {type: integer}
                  nominal_model_id: {type: integer, nullable: true}
                  frequencies_hz: {type: array, items: {type: number}}
                  models:
                    type: array
                    items:
                      type: object
                      properties:
                        model_id: {type: integer}
                        magnitude_db: {type: array, items: {type: number}}
                        phase_deg: {type: array, items: {type: number}}

  /api/v1/controllers:
    get:
      summary: List controllers
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: model_id, in: query, schema: {type: integer, minimum: 1}}
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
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
                name: {type: string}
                model_id: {type: integer, minimum: 1}
                ts: {type: number, default: 0.005}
                limits: {$ref: '#/components/schemas/Limits'}
                transfer_function:
                  type: object
                  additionalProperties: false
                  required: [num, den]
                  properties:
                    num: {type: array, items: {type: number}}
                    den: {type: array, items: {type: number}}
                    ts: {type: number, default: 0}
                state_space: {$ref: '#/components/schemas/ModelJson'}
                controller: {$ref: '#/components/schemas/ControllerJson'}
      responses:
        '201': {description: Created, content: {application/json: {schema: {$ref: '#/components/schemas/Controller'}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /api/v1/controllers/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One controller - the Controller JSON of design.md section 3 plus id
      responses:
        '200': {description: The controller, content: {application/json: {schema: {$ref: '#/components/schemas/Controller'}}}}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      summary: Remove a controller without deployments
      responses:
        '204': {description: Removed}
        '409': {$ref: '#/components/responses/Problem'}

  /api/v1/jobs:
    get:
      summary: List jobs
      parameters:
        - {$ref: '#/components/parameters/limit'}
        - {$ref: '#/components/parameters/offset'}
        - {name: status, in: query, schema: {type: string, enum: [queued, running, succeeded, failed, cancelled]}}
        - {name: kind, in: query, schema: {type: string, enum: [identify, design, analyze, compare]}}
      responses:
        '200': {$ref: '#/components/responses/List'}
    post:
      summary: Submit a job (identify, design, analyze or compare); it runs on a worker
      parameters:
        - {$ref: '#/components/parameters/idempotency_key'}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/JobRequest'}
      responses:
        '202': {description: Queued, content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}}
        '400': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/jobs/{id}:
    parameters: [{$ref: '#/components/parameters/id'}]
    get:
      summary: One job with status, progress, result links and error
      responses:
        '200': {description: The job, content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}}
        '404': {$ref: '#/components/responses/Problem'}
  /api/v1/jobs/{id}/cancel:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Cancel a queued or running job
      description: >-
        A queued job is cancelled at once. A running one stops at its executor's next check (between
        its phases and at every progress update); its result is discarded and its status becomes
        cancelled.
      responses:
        '200': {description: The job, content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}}
        '409': {$ref: '#/components/responses/Problem'}
  /api/v1/jobs/{id}/rerun:
    parameters: [{$ref: '#/components/parameters/id'}]
    post:
      summary: Queue a new job with the same request (e.g. one a crash marked failed)
      responses:
        '202': {description: Queued, content: {application/json: {schema: {$ref: '#/components/schemas/Job'}}}}
        '409': {$ref: '#/components/responses/Problem'}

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
  responses:
    Problem:
      description: An error (RFC 9457)
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    List:
      description: One page of items
      content:
        application/json:
          schema:
            type: object
            properties:
              items: {type: array, items: {type: object}}
              total: {type: integer}
              limit: {type: integer}
              offset: {type: integer}
              next: {type: string, nullable: true}
  schemas:
    Problem:
      type: object
      properties:
        type: {type: string}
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
        rpm: {type: number, nullable: true}
        oil_psi: {type: number, nullable: true}
        oil_temp_c: {type: number, nullable: true}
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
        revoked_at: {type: string, nullable: true}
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
        last_seen_at: {type: string, nullable: true}
        created_at: {type: string}
        agent_token: {type: string, description: Only in the response to POST}
    Experiment:
      type: object
      properties:
        id: {type: integer}
        bench_id: {type: integer, nullable: true}
        kind: {type: string, enum: [import, prbs, step, open_loop]}
        name: {type: string}
        status: {type: string, enum: [pending, running, complete, failed, stopped]}
        error: {type: string, nullable: true, description: why a commanded experiment failed or stopped}
        agent_checksum: {type: string, nullable: true, description: the agent's checksum of what it recorded (the server compares it with what it stored)}
        input_period_s: {type: number}
        kp: {type: number, nullable: true}
        operating_point: {$ref: '#/components/schemas/OperatingPoint'}
        metadata: {type: object}
        config: {type: object}
        tick_count: {type: integer}
        measurement_count: {type: integer}
        duration_s: {type: number}
        created_at: {type: string}
        links: {type: object}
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
            experiment_id: {type: integer, nullable: true}
            family_id: {type: integer, nullable: true}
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
        nominal_model_id: {type: integer, nullable: true}
        models: {type: array, items: {type: object}}
        links: {type: object}
    ControllerJson:
      type: object
      description: Controller JSON of design.md section 3
      properties:
        kind: {type: string, enum: [pi, occ, occ_integrator, occ_dual_input, manual]}
        continuous: {$ref: '#/components/schemas/ModelJson'}
        discrete: {$ref: '#/components/schemas/ModelJson'}
        design: {type: object}
        limits: {$ref: '#/components/schemas/Limits'}
    Controller:
      allOf:
        - {$ref: '#/components/schemas/ControllerJson'}
        - type: object
          properties:
            id: {type: integer}
            name: {type: string}
            source: {type: string, enum: [designed, entered]}
            model_id: {type: integer, nullable: true}
            created_at: {type: string}
    JobRequest:
      type: object
      additionalProperties: false
      required: [kind]
      description: |
        identify: experiment_id, optional family_id and name; params as vvtctl identify: markov,
        order (integer or "auto"), method (indirect|direct), kp (default the CSV's "# kp:"),
        remove_mode_hz, covariance (markov: R_i from the Markov parameters, the default; data: plus the
        residual's resonance, so 4th-order models carry the engine-cycle mode), and further reference_nominal, settle_s, impulse_length, max_auto_order,
        drift. Result {"model_id"}; the model body is the identification JSON.
        design: model_id, optional name; params as vvtctl design: variant (single|integrator|
        dual_input|pi; occ, occ_integrator, occ_dual_input also accepted), wp, v, r (1 or 2
        entries), ybar or q, bench_ts, alpha, update
        (secant, the default, or fixed: the paper's q <- q (Y/Ybar)^alpha), max_iterations, limits {u_min, u_max}, kp and ki
        (pi), domain (discrete: the stored model as is, the default; continuous: its continuous
        form). Result {"controller_id"}.
        analyze: model_id, controller_id; params as vvtctl analyze: step, duration, band, sampled,
        ratio, quant, u0, umin, umax. Result {"model_id", "controller_id", "analysis": the vvtctl
        analyze JSON}. With sampled, analysis.sampled.loop is the loop measured every tick and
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
        name: {type: string}
        params: {type: object}
        time_limit_s:
          type: integer
          minimum: 1
          maximum: 86400
          description: >-
            The job stops at its first check past this many seconds from its start and fails
            naming the limit (default: the server's --job-time-limit-s, 600).
    Job:
      type: object
      properties:
        id: {type: integer}
        kind: {type: string, enum: [identify, design, analyze, compare]}
        status: {type: string, enum: [queued, running, succeeded, failed, cancelled]}
        progress: {type: number, minimum: 0, maximum: 1}
        request: {$ref: '#/components/schemas/JobRequest'}
        result:
          type: object
          nullable: true
          description: identify {"model_id"}, design {"controller_id"}, analyze {"metrics", ...}
        error: {type: string, nullable: true}
        rerun_of: {type: integer, nullable: true}
        created_at: {type: string}
        started_at: {type: string, nullable: true}
        finished_at: {type: string, nullable: true}
        cancel_requested: {type: boolean}
        links: {type: object}
