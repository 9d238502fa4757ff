asyncapi: 3.0.0
info:
  title: vvtlab agent protocol
  version: "1"
  description: |
    The WebSocket between a bench agent (vvt-agent) and vvt-server. The agent connects to
    /api/v1/agents/connect with `Authorization: Bearer <bench agent token>` (the token that
    POST /api/v1/benches returned once). Every frame is a UTF-8 text frame holding one JSON object
    with a "type"; binary frames are refused with close code 1003. Frames are at most 1 MiB.

    The agent sends `hello` first, within 5 s. The messages that must not be lost (`samples`,
    `fault`, `experiment_done`) carry a per-bench `seq`. The server answers `welcome` with the last
    seq it applied for the bench; the agent resends every such message after it, in order. The
    server applies `seq` only if it is the applied one plus 1 (in the same transaction that stores
    it), answers an older seq with `ack {duplicate: true}` without applying it, and answers a gap
    with `error {code: seq_gap}`.
    Heartbeats are WebSocket pings, both ways, every second; a side that hears nothing for 2 s
    closes the link. The agent reconnects with exponential backoff and jitter; a lost link never
    stops its 5 ms control loop. An agent may be given several server replicas (vvt-agent
    --server A,B,...): it moves on to the next one when its link is lost or a connect fails, and
    on each connection follows that server's welcome (its last applied seq), so the replicas must
    share their storage.

    Close codes: 1000 normal, 1001 going away, 1002 protocol error (after an error message),
    1003 binary frame, 1008 policy (hello not first, hello twice), 1009 frame too big,
    4001 unauthorized, 4002 no hello within 5 s, 4003 replaced by a newer connection of the same
    bench, 4004 hello names another bench than the token's, 4005 protocol version unsupported,
    4008 rate limited.
defaultContentType: application/json
servers:
  local:
    host: 127.0.0.1:8080
    protocol: ws
    pathname: /api/v1/agents/connect
channels:
  agent:
    address: /api/v1/agents/connect
    messages:
      hello: {$ref: '#/components/messages/hello'}
      samples: {$ref: '#/components/messages/samples'}
      status: {$ref: '#/components/messages/status'}
      fault: {$ref: '#/components/messages/fault'}
      experiment_done: {$ref: '#/components/messages/experiment_done'}
      controller_ack: {$ref: '#/components/messages/controller_ack'}
      telemetry: {$ref: '#/components/messages/telemetry'}
      welcome: {$ref: '#/components/messages/welcome'}
      ack: {$ref: '#/components/messages/ack'}
      start_experiment: {$ref: '#/components/messages/start_experiment'}
      stop: {$ref: '#/components/messages/stop'}
      deploy_controller: {$ref: '#/components/messages/deploy_controller'}
      set_operating_point: {$ref: '#/components/messages/set_operating_point'}
      error: {$ref: '#/components/messages/error'}
  stream:
    address: /api/v1/stream
    description: |
      Live data for browsers and scripts. Authenticate with a single-use ticket from
      POST /api/v1/stream/tickets (valid 30 s): /api/v1/stream?ticket=T. Send subscribe with the
      bench ids to follow. The server sends each subscribed bench's telemetry about 10 times a
      second (one frame per run of contiguous ticks of one phase, as the agent sent them) and
      its live status every second. A subscriber that reads slowly gets coalesced frames (at
      most the last 30 s per bench), never an unbounded queue; the agents never wait for it.
      The connection counts against the server's connection caps for its whole life.
      `vvtctl stream` is a client of this channel. Close codes: 4001 (missing, expired or used
      ticket), 1003 (binary frame), 1008 (too many invalid frames), 4008 (rate limited).
    messages:
      subscribe: {$ref: '#/components/messages/subscribe'}
      unsubscribe: {$ref: '#/components/messages/unsubscribe'}
      stream_telemetry: {$ref: '#/components/messages/stream_telemetry'}
      bench_status: {$ref: '#/components/messages/bench_status'}
      stream_error: {$ref: '#/components/messages/error'}
operations:
  streamClientSends:
    action: receive
    channel: {$ref: '#/channels/stream'}
    messages:
      - {$ref: '#/channels/stream/messages/subscribe'}
      - {$ref: '#/channels/stream/messages/unsubscribe'}
  streamServerSends:
    action: send
    channel: {$ref: '#/channels/stream'}
    messages:
      - {$ref: '#/channels/stream/messages/stream_telemetry'}
      - {$ref: '#/channels/stream/messages/bench_status'}
      - {$ref: '#/channels/stream/messages/stream_error'}
  agentSends:
    action: receive
    channel: {$ref: '#/channels/agent'}
    summary: Messages from the agent to the server.
    messages:
      - {$ref: '#/channels/agent/messages/hello'}
      - {$ref: '#/channels/agent/messages/samples'}
      - {$ref: '#/channels/agent/messages/status'}
      - {$ref: '#/channels/agent/messages/fault'}
      - {$ref: '#/channels/agent/messages/experiment_done'}
      - {$ref: '#/channels/agent/messages/controller_ack'}
      - {$ref: '#/channels/agent/messages/telemetry'}
      - {$ref: '#/channels/agent/messages/error'}
  serverSends:
    action: send
    channel: {$ref: '#/channels/agent'}
    summary: Messages from the server to the agent.
    messages:
      - {$ref: '#/channels/agent/messages/welcome'}
      - {$ref: '#/channels/agent/messages/ack'}
      - {$ref: '#/channels/agent/messages/start_experiment'}
      - {$ref: '#/channels/agent/messages/stop'}
      - {$ref: '#/channels/agent/messages/deploy_controller'}
      - {$ref: '#/channels/agent/messages/set_operating_point'}
      - {$ref: '#/channels/agent/messages/error'}
components:
  schemas:
    OperatingPoint:
      type: object
      additionalProperties: false
      properties:
        rpm: {type: number, minimum: 600, maximum: 3000}
        oil_psi: {type: number, minimum: 30, maximum: 80}
        oil_temp_c: {type: number, minimum: -20, maximum: 150}
    Plan:
      type: object
      description: prbs_id (kp, prbs_order, amplitude_deg, nominal_deg, periods, hold, settle_s),
        step_test (controller, steps_deg, hold_s, settle_s) or open_loop (volts, switch_times_s,
        duration_s); u0 and duration_s for all.
      required: [kind]
      properties:
        kind: {type: string, enum: [prbs_id, step_test, open_loop]}
    LoopStats:
      type: object
      description: >-
        The bench's control loop since the agent started. jitter: the lateness of the bench's tick
        start against its deadline (on a fleet thread, after the benches ticked before it in the
        round). overruns: deadlines the bench missed (its round had not ended by the next one).
        exec: the bench's own tick.
      required: [ticks, overruns, jitter_p99_us, jitter_max_us, exec_mean_us, exec_max_us]
      properties:
        ticks: {type: integer}
        overruns: {type: integer}
        jitter_p99_us: {type: number}
        jitter_max_us: {type: number}
        exec_mean_us: {type: number}
        exec_max_us: {type: number}
  messages:
    hello:
      payload:
        type: object
        required: [type, bench, protocol_version, driver, capabilities, operating_point, period_s, last_acked_seq]
        additionalProperties: false
        properties:
          type: {const: hello}
          bench: {type: string, maxLength: 100}
          protocol_version: {type: integer, const: 1}
          driver: {type: string, enum: [sim, udp, replay]}
          capabilities: {type: array, items: {type: string}}
          operating_point: {$ref: '#/components/schemas/OperatingPoint'}
          period_s: {type: number, exclusiveMinimum: 0}
          last_acked_seq: {type: integer, minimum: 0}
    samples:
      payload:
        type: object
        required: [type, seq, experiment_id, first_tick, r, u, y_time, y]
        additionalProperties: false
        properties:
          type: {const: samples}
          seq: {type: integer, minimum: 1}
          experiment_id: {type: integer, minimum: 1}
          first_tick: {type: integer, minimum: 0, description: must equal the ticks stored so far}
          r: {type: array, items: {type: number}, minItems: 1, maxItems: 4096}
          u: {type: array, items: {type: number}, maxItems: 4096}
          y_time: {type: array, items: {type: number}, description: s from the start of the record, increasing}
          y: {type: array, items: {type: number}}
    status:
      payload:
        type: object
        required: [type, activity, progress, controller, controller_version, operating_point, loop, unacked_batches]
        properties:
          type: {const: status}
          activity: {type: string, enum: [idle, experiment]}
          experiment_id: {type: [integer, "null"]}
          progress: {type: number, minimum: 0, maximum: 1}
          controller: {type: string, enum: [baseline, deployed, experiment, fallback]}
          controller_version: {type: integer}
          operating_point: {$ref: '#/components/schemas/OperatingPoint'}
          loop: {$ref: '#/components/schemas/LoopStats'}
          unacked_batches: {type: integer}
          realtime_priority: {type: boolean}
          server_url: {type: string, maxLength: 300, description: "Only from an agent given several server replicas: the one it is connected to"}
          failovers: {type: integer, minimum: 0, description: "Only from an agent given several server replicas: how many times it was welcomed by another replica than the one before"}
    fault:
      payload:
        type: object
        required: [type, seq, reason, tick, controller_version]
        properties:
          type: {const: fault}
          seq: {type: integer, minimum: 1}
          reason: {type: string, enum: [non_finite_output, saturated_too_long, measurement_non_finite, measurement_out_of_range, measurement_stale]}
          tick: {type: integer, description: loop tick at which the PI took over}
          experiment_id: {type: [integer, "null"]}
          controller_version: {type: integer}
    experiment_done:
      payload:
        type: object
        required: [type, seq, experiment_id, status, tick_count, measurement_count, checksum]
        properties:
          type: {const: experiment_done}
          seq: {type: integer, minimum: 1}
          experiment_id: {type: integer}
          status: {type: string, enum: [complete, failed, stopped]}
          reason: {type: string}
          tick_count: {type: integer}
          measurement_count: {type: integer}
          checksum: {type: string, description: FNV-1a of the ticks and of the measurements, "hex:hex"}
    controller_ack:
      payload:
        type: object
        required: [type, deployment_id, version, accepted]
        properties:
          type: {const: controller_ack}
          deployment_id: {type: integer}
          version: {type: integer}
          accepted: {type: boolean}
          reason: {type: string}
    telemetry:
      summary: Every tick of the loop for live plots (not stored, not resent), about every 50 ms.
      description: |
        One frame holds contiguous ticks of one phase only: idle, an experiment's settling, or its
        record. A restarted bench clock, or the start or end of a record, starts a new frame.
      payload:
        type: object
        required: [type, t0_s, dt_s, r, u, y]
        properties:
          type: {const: telemetry}
          t0_s: {type: number, description: driver clock of the first tick (s)}
          dt_s: {type: number}
          r: {type: array, items: {type: number}}
          u: {type: array, items: {type: number}}
          y: {type: array, items: {type: [number, "null"]}, description: held measurement; null when not a number}
          experiment_id: {type: integer, minimum: 1, description: the experiment running on these ticks (absent when idle)}
          first_tick: {type: integer, minimum: 0, description: "record index of the first tick (the k of the stored samples); absent while idle or settling; only with experiment_id"}
    subscribe:
      payload:
        type: object
        required: [type, benches]
        properties:
          type: {const: subscribe}
          benches: {type: array, items: {type: integer}, maxItems: 256}
          telemetry:
            type: boolean
            default: true
            description: false subscribes to the benches' bench_status only (no telemetry frames); subscribing again changes it
    unsubscribe:
      payload:
        type: object
        required: [type, benches]
        properties:
          type: {const: unsubscribe}
          benches: {type: array, items: {type: integer}}
    stream_telemetry:
      name: telemetry
      payload:
        type: object
        required: [type, bench_id, t0_s, dt_s, r, u, y]
        properties:
          type: {const: telemetry}
          bench_id: {type: integer}
          t0_s: {type: number}
          dt_s: {type: number}
          r: {type: array, items: {type: number}}
          u: {type: array, items: {type: number}}
          y: {type: array, items: {type: [number, "null"]}}
          experiment_id: {type: integer, description: as in the agent's telemetry}
          first_tick: {type: integer, description: as in the agent's telemetry}
          dropped: {type: integer, description: ticks dropped for this subscriber since the last frame}
    bench_status:
      payload:
        type: object
        required: [type, bench_id, live]
        properties:
          type: {const: bench_status}
          bench_id: {type: integer}
          live: {type: object, description: as in GET /api/v1/benches/{id}}
    welcome:
      payload:
        type: object
        required: [type, bench_id, last_seq, heartbeat_s]
        properties:
          type: {const: welcome}
          bench_id: {type: integer}
          last_seq: {type: integer}
          heartbeat_s: {type: number}
    ack:
      payload:
        type: object
        required: [type, seq]
        properties:
          type: {const: ack}
          seq: {type: integer}
          duplicate: {type: boolean}
    start_experiment:
      payload:
        type: object
        required: [type, experiment_id, plan, seed]
        properties:
          type: {const: start_experiment}
          experiment_id: {type: integer}
          plan: {$ref: '#/components/schemas/Plan'}
          seed: {type: integer}
    stop:
      payload:
        type: object
        required: [type]
        properties:
          type: {const: stop}
          experiment_id: {type: [integer, "null"]}
    deploy_controller:
      payload:
        type: object
        required: [type, deployment_id, version, controller]
        properties:
          type: {const: deploy_controller}
          deployment_id: {type: integer}
          version: {type: integer}
          controller: {type: object, description: Controller JSON (design.md section 3)}
    set_operating_point:
      payload:
        type: object
        required: [type, operating_point]
        properties:
          type: {const: set_operating_point}
          operating_point: {$ref: '#/components/schemas/OperatingPoint'}
    error:
      payload:
        type: object
        required: [type, code]
        properties:
          type: {const: error}
          code: {type: string, description: "malformed_json, unknown_type, invalid_field, seq_gap, not_running, rate_limited, ..."}
          message: {type: string}
          seq: {type: integer}
