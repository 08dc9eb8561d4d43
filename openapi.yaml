openapi: 3.1.0
info:
  title: tolplan
  version: 0.1.0
  description: >
    Tolerance-allocation service for rocket manufacturing. A quality mix (a Cp per manufacturing step)
    is evaluated by a Monte Carlo of imperfect rockets flown by the G6DOF model; the work runs as
    durable jobs and the results are stored in SQLite. With an API token configured, every route but
    /api/health needs `Authorization: Bearer <token>`. Every error has the body `Error`.
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []
paths:
  /api/health:
    get:
      summary: Liveness, database and queue depth
      security: []
      responses:
        "200":
          description: The service answers.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Health" }
  /api/rockets:
    get:
      summary: Stored rocket designs
      responses:
        "200":
          description: Every stored design (id, name, time).
          content:
            application/json:
              schema: { $ref: "#/components/schemas/RocketList" }
        "401": { $ref: "#/components/responses/Unauthorized" }
    post:
      summary: Validate and store a rocket design
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [design]
              additionalProperties: false
              properties:
                design: { $ref: "#/components/schemas/RocketDesign" }
      responses:
        "201":
          description: Stored (or found stored before), with its mass properties.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Rocket" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/rockets/reference:
    get:
      summary: The built-in 122 mm reference rocket
      responses:
        "200":
          description: The reference design (id null) and its mass properties.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Rocket" }
        "401": { $ref: "#/components/responses/Unauthorized" }
  /api/rockets/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A stored rocket design
      responses:
        "200":
          description: The design and its mass properties.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Rocket" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/cost-tables:
    get:
      summary: Every cost table at its latest version
      responses:
        "200":
          description: The tables.
          content:
            application/json:
              schema:
                type: object
                required: [cost_tables]
                properties:
                  cost_tables:
                    type: array
                    items: { $ref: "#/components/schemas/CostTableVersion" }
        "401": { $ref: "#/components/responses/Unauthorized" }
    post:
      summary: Create a cost table (version 1)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [name, table]
              additionalProperties: false
              properties:
                name: { type: string, minLength: 1 }
                table: { $ref: "#/components/schemas/CostTable" }
          text/csv:
            schema:
              type: string
              description: "One row per level: characteristic,level,cp,cost, optionally cpk (empty when centred) and currency, in any order, with a header row. A bad row is refused with its line and column as the field (e.g. \"line 3, cp\")."
      parameters:
        - { name: name, in: query, required: false, schema: { type: string }, description: "The table's name, for a CSV body." }
        - { name: currency, in: query, required: false, schema: { type: string }, description: "Its currency, for a CSV body without a currency column." }
      responses:
        "201":
          description: Created.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/CostTableVersion" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/cost-tables/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A cost table at its latest version
      responses:
        "200":
          description: "The latest version; as CSV (the table alone, currency on every row) for Accept: text/csv."
          content:
            application/json:
              schema: { $ref: "#/components/schemas/CostTableVersion" }
            text/csv:
              schema: { type: string }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
    put:
      summary: Update a cost table; the update is a new version and the old ones are kept
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [table]
              additionalProperties: false
              properties:
                table: { $ref: "#/components/schemas/CostTable" }
          text/csv:
            schema:
              type: string
              description: "One row per level: characteristic,level,cp,cost, optionally cpk (empty when centred) and currency, in any order, with a header row. A bad row is refused with its line and column as the field (e.g. \"line 3, cp\")."
      parameters:
        - { name: currency, in: query, required: false, schema: { type: string }, description: "The currency, for a CSV body without a currency column." }
      description: Every optimisation goal on the table is solved again with the new version (see its history).
      responses:
        "200":
          description: The new version, and the goals solved again.
          content:
            application/json:
              schema:
                allOf:
                  - { $ref: "#/components/schemas/CostTableVersion" }
                  - type: object
                    required: [resolved_goals]
                    properties:
                      resolved_goals:
                        type: array
                        items: { $ref: "#/components/schemas/Resolved" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/cost-tables/{id}/versions:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: Every version of a cost table, oldest first
      responses:
        "200":
          description: The versions.
          content:
            application/json:
              schema:
                type: object
                required: [versions]
                properties:
                  versions:
                    type: array
                    items: { $ref: "#/components/schemas/CostTableVersion" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/cost-tables/{id}/tradeoff:
    parameters:
      - $ref: "#/components/parameters/Id"
      - name: surface_id
        in: query
        required: true
        description: A fitted dispersion surface.
        schema: { type: integer, format: int64 }
      - name: area_kind
        in: query
        required: false
        schema: { $ref: "#/components/schemas/AreaKind" }
    get:
      summary: The trade-off curve of a cost table on a surface
      description: Every non-dominated mix (none is as cheap and smaller), by increasing cost and decreasing area.
      responses:
        "200":
          description: The curve (`points` is null past 2^20 mixes).
          content:
            application/json:
              schema:
                type: object
                required: [cost_table_id, cost_table_version, surface_id, area_kind, currency, points]
                properties:
                  cost_table_id: { type: integer }
                  cost_table_version: { type: integer }
                  surface_id: { type: integer }
                  area_kind: { $ref: "#/components/schemas/AreaKind" }
                  currency: { type: string }
                  points:
                    oneOf:
                      - { type: "null" }
                      - { type: array, items: { $ref: "#/components/schemas/NamedMix" } }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The surface is still being computed.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/evaluations:
    post:
      summary: Evaluate a quality mix
      description: >
        Answers 202 with a job, or 200 at once with the stored evaluation when the same request
        (the same canonical inputs and model version) was computed before.
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/EvaluationRequest" }
      responses:
        "200":
          description: Computed before; the stored evaluation.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Evaluation" }
        "202":
          description: Queued (or already running) as a job.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Accepted" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /api/evaluations/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: An evaluation, its statistics and its impacts
      responses:
        "200":
          description: "The evaluation as JSON, or its impacts as CSV with the header Accept: text/csv."
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Evaluation" }
            text/csv:
              schema: { type: string, description: "sample,range_m,drift_m,time_s, one row per impact" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/surfaces:
    post:
      summary: Compute a dispersion surface
      description: >
        method linear (the default): the impact's derivatives from at most 4N + 1 perturbed flights,
        and a linearity check at ±3σ, in the request (done at once, 200); a characteristic whose
        check fails gets its terms from a Monte Carlo run (then 202 while it runs).
        method monte_carlo: one evaluation per characteristic with only its error active at low
        quality fits its contribution to the range and drift variances; mixed plans check it. They
        run as evaluation jobs (and share the evaluations' cache); the fit and its check are stored
        once they are done.
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/SurfaceRequest" }
      responses:
        "200":
          description: Computed before; the stored surface.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Surface" }
        "202":
          description: Its evaluations are queued or running.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Surface" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /api/surfaces/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A dispersion surface, with its check against mixed plans when done
      responses:
        "200":
          description: The surface (state computing or done).
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Surface" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/surfaces/{id}/contributions:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      summary: What drives the dispersion of any mix on a fitted surface (a Pareto table)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              required: [mix]
              additionalProperties: false
              properties:
                mix: { $ref: "#/components/schemas/QualityMix" }
      responses:
        "200":
          description: Each term's share of the predicted range and drift variances and of the area, largest area share first.
          content:
            application/json:
              schema:
                type: object
                required: [surface_id, method, mix, range_sd_m, drift_sd_m, paper_area_m2, contributions]
                properties:
                  surface_id: { type: integer }
                  method: { $ref: "#/components/schemas/SurfaceMethod" }
                  mix: { $ref: "#/components/schemas/QualityMix" }
                  range_sd_m: { type: number }
                  drift_sd_m: { type: number }
                  paper_area_m2: { type: number }
                  contributions: { type: array, items: { $ref: "#/components/schemas/Contribution" } }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The surface is still being computed.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/optimisations:
    get:
      summary: Every optimisation goal with its latest solution in brief
      responses:
        "200":
          description: The goals.
          content:
            application/json:
              schema:
                type: object
                required: [optimisations]
                properties:
                  optimisations:
                    type: array
                    items:
                      type: object
                      required: [id, name, cost_table_id, surface_id, created_at, latest]
                      properties:
                        id: { type: integer }
                        name: { type: string }
                        cost_table_id: { type: integer }
                        surface_id: { type: integer }
                        created_at: { type: string }
                        latest:
                          oneOf:
                            - { type: "null" }
                            - type: object
                              required: [version, reason, created_at, cost, mix, feasible, area_m2]
                              properties:
                                version: { type: integer }
                                reason: { $ref: "#/components/schemas/SolveReason" }
                                created_at: { type: string }
                                cost: { type: number }
                                mix: { $ref: "#/components/schemas/LevelMix" }
                                feasible: { type: boolean }
                                area_m2: { type: number }
        "401": { $ref: "#/components/responses/Unauthorized" }
    post:
      summary: Post a goal; its cheapest mix, proved
      description: >
        Stores the goal and fits (or finds) its dispersion surface. With the surface cached the goal is
        solved at once (201); otherwise the surface's runs are jobs (202) and the goal is solved on the
        first read after they finish. Each solution submits a confirming Monte Carlo run of its mix.
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/GoalRequest" }
      responses:
        "201":
          description: Solved.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Goal" }
        "202":
          description: Stored; waiting for its surface.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Goal" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /api/optimisations/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A goal with its latest solution
      responses:
        "200":
          description: The goal (state solved, solving, or waiting_for_surface). Reading a goal never solves it.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Goal" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/optimisations/{id}/history:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: Every version of a goal's solution, oldest first, each with what changed
      responses:
        "200":
          description: The versions.
          content:
            application/json:
              schema:
                type: object
                required: [id, versions]
                properties:
                  id: { type: integer }
                  versions:
                    type: array
                    items: { $ref: "#/components/schemas/SolutionVersion" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/jobs:
    get:
      summary: The newest 100 jobs
      responses:
        "200":
          description: The jobs, newest first.
          content:
            application/json:
              schema:
                type: object
                required: [jobs]
                properties:
                  jobs:
                    type: array
                    items: { $ref: "#/components/schemas/Job" }
        "401": { $ref: "#/components/responses/Unauthorized" }
  /api/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: A job's state, progress and time left
      responses:
        "200":
          description: The job.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Job" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/jobs/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      summary: Cancel a queued or running job
      responses:
        "200":
          description: Cancelled.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Job" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The job has already ended.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Error" }
  /api/jobs/{id}/events:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      summary: Live progress as server-sent events
      description: One `progress` event, whose data is a `Job`, each time the job's state or samples done change; the stream ends after a finished job's event.
      responses:
        "200":
          description: The event stream.
          content:
            text/event-stream:
              schema: { type: string }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    Id:
      name: id
      in: path
      required: true
      schema: { type: integer, format: int64 }
  responses:
    BadRequest:
      description: The body is not JSON of the right shape; `field` is the JSON path.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Invalid:
      description: The input is well-formed but breaks a rule; `field` names it.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    Unauthorized:
      description: A token is required (Authorization Bearer) and was missing or wrong.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    NotFound:
      description: No such resource.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
    PayloadTooLarge:
      description: The body is over 1 MiB.
      content:
        application/json:
          schema: { $ref: "#/components/schemas/Error" }
  schemas:
    Error:
      type: object
      required: [error]
      additionalProperties: false
      properties:
        error:
          type: object
          required: [status, code, message]
          additionalProperties: false
          properties:
            status: { type: integer }
            code:
              type: string
              enum: [bad_request, invalid, unauthorized, not_found, conflict, payload_too_large, queue_full, internal]
            message: { type: string }
            field: { type: string, description: "The field (JSON path) that broke a rule." }
    Health:
      type: object
      required: [status, database, queue_depth]
      properties:
        status: { type: string, enum: [ok, degraded] }
        database: { type: boolean }
        queue_depth: { type: [integer, "null"] }
    RocketDesign:
      type: object
      description: A rocket design document; see `tolplan design` for the reference one. Validated by the server.
      required: [name, length_m, reference_diameter_m, parts, motor, aerodynamics, launcher]
      properties:
        characteristics:
          type: array
          description: "The controlled characteristics (the process steps a mix and a cost table name). Absent or empty: the paper's four."
          items: { $ref: "#/components/schemas/Characteristic" }
    MassProperties:
      type: object
      required: [mass_kg, cg_from_nose_m, ix_kg_m2, iy_kg_m2, iz_kg_m2]
      properties:
        mass_kg: { type: number }
        cg_from_nose_m: { type: number }
        ix_kg_m2: { type: number }
        iy_kg_m2: { type: number }
        iz_kg_m2: { type: number }
    Rocket:
      type: object
      required: [id, name, design, mass_properties]
      properties:
        id: { type: [integer, "null"] }
        name: { type: string }
        created_at: { type: string }
        design: { $ref: "#/components/schemas/RocketDesign" }
        mass_properties: { $ref: "#/components/schemas/MassProperties" }
    RocketList:
      type: object
      required: [rockets]
      properties:
        rockets:
          type: array
          items:
            type: object
            required: [id, name, created_at]
            properties:
              id: { type: integer }
              name: { type: string }
              created_at: { type: string }
    CostTable:
      type: object
      required: [currency, steps]
      additionalProperties: false
      properties:
        currency: { type: string }
        steps:
          type: array
          items:
            type: object
            required: [step, levels]
            additionalProperties: false
            properties:
              step: { $ref: "#/components/schemas/Step" }
              levels:
                type: array
                items:
                  type: object
                  required: [level, cp, cost]
                  additionalProperties: false
                  properties:
                    level: { type: string }
                    cp: { type: number, minimum: 0.1, maximum: 10 }
                    cpk: { type: number, exclusiveMinimum: 0, description: "The level's Cpk (0 < Cpk ≤ Cp): the process mean sits off the middle of the limits by (Cp − Cpk)·3σ." }
                    cost: { type: number, minimum: 0 }
    CostTableVersion:
      type: object
      required: [id, name, version, created_at, table]
      properties:
        id: { type: integer }
        name: { type: string }
        version: { type: integer, minimum: 1 }
        created_at: { type: string }
        table: { $ref: "#/components/schemas/CostTable" }
    Step:
      type: string
      description: "The name of one of the design's characteristics (the reference design has warhead, warhead_chamber, propellant and nozzle)."
      pattern: "^[a-z0-9_]{1,64}$"
    Quality:
      description: "A level (LQ, SQ, HQ, with Cp 0.8335, 1.165, 1.835), none (no error), or a Cp from 0.1 to 10 (the range in which every rocket flies)."
      oneOf:
        - { type: string, enum: [LQ, SQ, HQ, none, lq, sq, hq, low, standard, high, perfect] }
        - { type: number, minimum: 0.1, maximum: 10 }
    QualitySpec:
      description: "A quality, or a quality with its centring: {level or cp, and mean (in the characteristic's unit) or cpk}."
      oneOf:
        - { $ref: "#/components/schemas/Quality" }
        - type: object
          additionalProperties: false
          properties:
            level: { type: string }
            cp: { type: number, minimum: 0.1, maximum: 10 }
            mean: { type: number, description: "The process mean, in the characteristic's unit." }
            cpk: { type: number, exclusiveMinimum: 0, description: "0 < Cpk ≤ Cp." }
    QualityMix:
      type: object
      description: "Characteristic name to its quality. An evaluation's mix names every characteristic of the design, each once."
      propertyNames: { pattern: "^[a-z0-9_]{1,64}$" }
      additionalProperties: { $ref: "#/components/schemas/QualitySpec" }
    Characteristic:
      type: object
      required: [name, label, kind, unit, lsl, usl]
      properties:
        name: { type: string, pattern: "^[a-z0-9_]{1,64}$" }
        label: { type: string }
        kind: { type: string, enum: [part_tilt, thrust_tilt, part_offset, part_mass, fin_cant, fin_tilt, impulse] }
        parts: { type: array, items: { type: string } }
        part: { type: string }
        pivot_station_m: { type: number }
        nose_force: { type: boolean }
        fin: { type: integer, minimum: 0 }
        unit: { type: string, enum: [deg, mm, kg, percent] }
        lsl: { type: number }
        usl: { type: number }
        nominal: { type: number }
    CharacteristicReport:
      type: object
      required: [name, label, unit, lsl, usl, quality, cp, cpk, mean, sigma, ppm_out_of_spec]
      properties:
        name: { type: string }
        label: { type: string }
        unit: { type: string }
        lsl: { type: number }
        usl: { type: number }
        quality: { type: string }
        cp: { type: [number, "null"] }
        cpk: { type: [number, "null"] }
        mean: { type: number, description: "The process mean, in unit." }
        sigma: { type: number, description: "σ = (USL − LSL)/(6 Cp), in unit." }
        ppm_out_of_spec: { type: number, description: "Expected parts out of specification per million, for a normal process." }
    Scenario:
      type: object
      additionalProperties: false
      properties:
        latitude_deg: { type: number, minimum: -89, maximum: 89, default: 45 }
        longitude_deg: { type: number, minimum: -180, maximum: 180, default: 0 }
        azimuth_deg: { type: number, minimum: -360, maximum: 360, default: 0 }
        site_altitude_m: { type: number, minimum: -500, maximum: 5000, default: 0 }
        aim:
          description: "A target range (at most the rocket's maximum range in the scenario, checked by flying it at submission) or a quadrant elevation."
          oneOf:
            - { type: object, required: [range_m], additionalProperties: false, properties: { range_m: { type: number, exclusiveMinimum: 0 } } }
            - { type: object, required: [qe_deg], additionalProperties: false, properties: { qe_deg: { type: number, minimum: 0.5, maximum: 85 } } }
        wind:
          type: object
          additionalProperties: false
          properties:
            speed_m_s: { type: number, minimum: 0, maximum: 60 }
            from_deg: { type: number, minimum: -360, maximum: 360 }
        earth: { type: string, enum: [rotating_sphere, flat_non_rotating] }
        dispersions:
          type: object
          additionalProperties: false
          description: "Dispersions no manufacturing step controls, sampled in every run and priced by nothing; they are a surface's baseline."
          properties:
            aim_elevation_sd_mrad: { type: number, minimum: 0 }
            aim_azimuth_sd_mrad: { type: number, minimum: 0 }
            wind_speed_sd_m_s: { type: number, minimum: 0 }
            wind_direction_sd_deg: { type: number, minimum: 0 }
            impulse_sd_percent: { type: number, minimum: 0 }
    EvaluationRequest:
      type: object
      required: [mix]
      additionalProperties: false
      properties:
        rocket_id: { type: [integer, "null"], description: "A stored rocket; the reference rocket when absent." }
        scenario: { $ref: "#/components/schemas/Scenario" }
        mix: { $ref: "#/components/schemas/QualityMix" }
        samples: { type: integer, minimum: 4, maximum: 100000, default: 1000 }
        seed: { type: integer, minimum: 0, default: 1 }
    SurfaceMethod:
      type: string
      enum: [linear, monte_carlo]
      description: "linear: impact derivatives (linear covariance analysis), no sampling error; monte_carlo: one run per characteristic, the paper's method."
    Contribution:
      type: object
      required: [name, range_var_m2, drift_var_m2, range_share, drift_share, area_share]
      properties:
        name: { type: string, description: "A characteristic, interactions or other dispersions." }
        range_var_m2: { type: number }
        drift_var_m2: { type: number }
        range_share: { type: number }
        drift_share: { type: number }
        area_share: { type: number, description: "Half the sum of the two variance shares: its part of d ln(area)." }
    Sensitivity:
      type: object
      required: [name, unit, vector, step, c_m_per_unit]
      properties:
        name: { type: string }
        unit: { type: string }
        vector: { type: boolean }
        step: { type: number, description: "Central-difference step, in unit: σ at low quality, or the scenario's σ." }
        c_m_per_unit: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "(range, drift) derivative at φ = 0° (vector) or of the scalar, m per unit." }
        s_m_per_unit: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "At φ = 90° (vector kinds only)." }
    LinearityCheck:
      type: object
      required: [name, shift_deviation, levels, share_at_worst, falls_back]
      properties:
        name: { type: string }
        shift_deviation: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "rms |shift − linear| / rms |linear| at σ and at 3σ." }
        levels:
          type: array
          items:
            type: object
            required: [level, cp, range_variance_error, drift_variance_error]
            properties:
              level: { type: string }
              cp: { type: number }
              range_variance_error: { type: number, description: "Linear over the fourth-order model, less 1." }
              drift_variance_error: { type: number }
        share_at_worst: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        falls_back: { type: boolean }
    SurfaceRequest:
      type: object
      additionalProperties: false
      properties:
        method: { $ref: "#/components/schemas/SurfaceMethod" }
        rocket_id: { type: [integer, "null"] }
        scenario: { $ref: "#/components/schemas/Scenario" }
        samples: { type: integer, minimum: 4, maximum: 100000, default: 1000 }
        seed: { type: integer, minimum: 0, default: 1 }
    Surface:
      type: object
      required: [id, state, created_at, request, runs_done, runs_total, result]
      properties:
        id: { type: integer }
        state: { type: string, enum: [computing, done] }
        created_at: { type: string }
        request: { type: object }
        runs_done: { type: integer }
        runs_total: { type: integer }
        result:
          oneOf:
            - { type: "null" }
            - type: object
              required: [surface, checks, max_abs_residual, additive_max_abs_residual, pairs_fitted, additive_within_tolerance, tolerance, evaluations]
              properties:
                surface:
                  type: object
                  required: [characteristics, range_m2_per_unit2, drift_m2_per_unit2, baseline_range_var_m2, baseline_drift_var_m2, n]
                  properties:
                    characteristics: { type: array, items: { $ref: "#/components/schemas/Characteristic" } }
                    range_m2_per_unit2: { type: array, items: { type: number }, description: "Range variance per squared unit of each characteristic's rms error, in the order of characteristics." }
                    drift_m2_per_unit2: { type: array, items: { type: number } }
                    baseline_range_var_m2: { type: number, description: "With every characteristic perfect: the scenario's other dispersions alone." }
                    baseline_drift_var_m2: { type: number }
                    n: { type: integer, description: "Rockets per run (Monte Carlo); a linear surface's paper area uses the k of 1000." }
                    method: { $ref: "#/components/schemas/SurfaceMethod" }
                    covariance_m2_per_unit2: { type: array, items: { type: number }, description: "Range–drift covariance per squared unit (linear surfaces)." }
                    baseline_covariance_m2: { type: number }
                    model_area_error: { type: number, description: "A linear surface's largest area error by its check (a fraction)." }
                    pairs:
                      type: array
                      description: "Interaction terms c·s_i·s_j, fitted from the mixed runs only when the additive model misses by more than the tolerance."
                      items:
                        type: object
                        required: [names, range_m2_per_unit2, drift_m2_per_unit2]
                        properties:
                          names: { type: array, items: { type: string }, minItems: 2, maxItems: 2 }
                          range_m2_per_unit2: { type: number }
                          drift_m2_per_unit2: { type: number }
                checks:
                  type: array
                  items:
                    type: object
                    required: [mix, direct_area_m2, predicted_area_m2, residual]
                    properties:
                      mix: { $ref: "#/components/schemas/QualityMix" }
                      direct_area_m2: { type: number }
                      predicted_area_m2: { type: number }
                      residual: { type: number }
                max_abs_residual: { type: number, description: "Of the surface as stored (in-sample when pairs were fitted)." }
                additive_max_abs_residual: { type: number }
                pairs_fitted: { type: boolean }
                additive_within_tolerance: { type: boolean }
                tolerance: { type: number }
                linear:
                  type: object
                  description: A linear surface's derivatives, its check, and the characteristics whose terms came from Monte Carlo runs.
                  required: [sensitivities, checks, fallback, baseline_fallback, flights_sensitivities, flights_check]
                  properties:
                    sensitivities: { type: array, items: { $ref: "#/components/schemas/Sensitivity" } }
                    checks: { type: array, items: { $ref: "#/components/schemas/LinearityCheck" } }
                    fallback: { type: array, items: { type: string } }
                    baseline_fallback: { type: boolean }
                    flights_sensitivities: { type: integer }
                    flights_check: { type: integer }
                evaluations:
                  type: array
                  items:
                    type: object
                    required: [role, evaluation_id]
                    properties:
                      role: { type: string, pattern: "^(baseline|single:[a-z0-9_]+|check:[0-9]{2,})$" }
                      evaluation_id: { type: integer }
    AreaKind:
      type: string
      enum: [paper, ellipse95]
      description: "paper: the ellipse on the half-widths of the two 95 % prediction intervals; ellipse95: the probability-calibrated 95 % ellipse."
    SolveReason:
      type: string
      enum: [created, cost_table_changed, nightly, reoptimize, confirmation_missed]
    LevelMix:
      type: object
      description: Characteristic name to level name.
      additionalProperties: { type: string }
    NamedMix:
      type: object
      required: [mix, cp, cost, area_m2]
      properties:
        mix: { $ref: "#/components/schemas/LevelMix" }
        cp: { type: object, additionalProperties: { type: number } }
        cost: { type: number }
        area_m2: { type: number }
    Resolved:
      type: object
      required: [goal_id, version, outcome]
      properties:
        goal_id: { type: integer }
        version: { type: [integer, "null"] }
        outcome:
          type: string
          enum: [solved, waiting_for_surface, pending]
          description: "solved: its latest version is on the table's latest version; waiting_for_surface: solved when its surface's last run finishes; pending: the table kept changing while it was solved, the server's duty pass solves it on the last version."
    GoalRequest:
      type: object
      required: [cost_table_id, target_area_m2]
      additionalProperties: false
      properties:
        name: { type: [string, "null"] }
        cost_table_id: { type: integer }
        target_area_m2: { type: number, exclusiveMinimum: 0 }
        area_kind: { $ref: "#/components/schemas/AreaKind" }
        confidence:
          type: [number, "null"]
          minimum: 0.5
          exclusiveMaximum: 1
          description: When given, the upper end of the area's one-sided interval at this confidence must meet the target.
        rocket_id: { type: [integer, "null"] }
        scenario: { $ref: "#/components/schemas/Scenario" }
        samples: { type: integer, minimum: 4, maximum: 100000, default: 1000 }
        seed: { type: integer, minimum: 0, default: 1 }
        confirm_seed:
          type: [integer, "null"]
          minimum: 0
          description: Seed of the confirming run; by default the surface's (the same random numbers). Another seed gives an independent check.
        method: { $ref: "#/components/schemas/SurfaceMethod" }
        held:
          $ref: "#/components/schemas/QualityMix"
          description: "The quality of each characteristic the cost table does not price (held, not optimised). A characteristic neither priced nor held is refused."
    Goal:
      type: object
      required: [id, name, created_at, state, request, cost_table_id, surface, versions, solution]
      properties:
        id: { type: integer }
        name: { type: string }
        created_at: { type: string }
        state:
          type: string
          enum: [solved, solving, waiting_for_surface]
          description: "solving: the surface is done and the first solution is being written (by the server's duty pass, within moments)."
        request: { type: object }
        cost_table_id: { type: integer }
        surface:
          type: object
          required: [id, state, runs_done, runs_total]
          properties:
            id: { type: integer }
            state: { type: string, enum: [computing, done] }
            runs_done: { type: integer }
            runs_total: { type: integer }
        versions: { type: integer }
        solution:
          oneOf:
            - { type: "null" }
            - { $ref: "#/components/schemas/SolutionVersion" }
    SolutionVersion:
      type: object
      required: [version, reason, created_at, cost_table_version, changes, result, confirmation]
      properties:
        version: { type: integer, minimum: 1 }
        reason: { $ref: "#/components/schemas/SolveReason" }
        created_at: { type: string }
        cost_table_version: { type: integer }
        round: { type: integer, minimum: 0, maximum: 3, description: "0 on new inputs; 1 to 3 for each correction by a confirming run that showed the target missed." }
        changes:
          type: object
          required: [previous_version]
          description: Against the version before (only previous_version, null, for the first).
          properties:
            previous_version: { type: [integer, "null"] }
            cost_table_version_before: { type: integer }
            cost_table_version_after: { type: integer }
            cost_before: { type: [number, "null"] }
            cost_after: { type: number }
            cost_change: { type: [number, "null"] }
            feasible_before: { type: [boolean, "null"] }
            feasible_after: { type: boolean }
            mix_changes:
              type: array
              items:
                type: object
                required: [step, from, to]
                properties:
                  step: { type: string }
                  from: { type: string }
                  to: { type: string }
        result: { $ref: "#/components/schemas/Solution" }
        confirmation:
          type: object
          required: [state, evaluation_id, area_m2, confirmed]
          description: The confirming Monte Carlo run of the chosen mix (the surface's samples; its seed, or confirm_seed).
          properties:
            state: { type: string, enum: [done, queued, running, failed, cancelled, not_submitted] }
            evaluation_id: { type: [integer, "null"] }
            area_m2: { type: [number, "null"] }
            confirmed: { type: [boolean, "null"], description: "Whether the run's area (of the goal's kind) meets the target." }
            verdict:
              oneOf:
                - { type: "null" }
                - type: object
                  required: [area_m2, area_ci95_m2, lower95_m2, upper95_m2, meets_target, holds_at_95, missed_at_95, range_sd_m, drift_sd_m, samples]
                  properties:
                    area_m2: { type: number }
                    area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
                    lower95_m2: { type: number, description: "One-sided 95 % lower bound." }
                    upper95_m2: { type: number, description: "One-sided 95 % upper bound." }
                    meets_target: { type: boolean }
                    holds_at_95: { type: boolean, description: "The upper bound meets the target." }
                    missed_at_95: { type: boolean, description: "Even the lower bound is above the target: the goal is corrected and solved again (at most three rounds)." }
                    range_sd_m: { type: number }
                    drift_sd_m: { type: number }
                    samples: { type: integer }
            job: { $ref: "#/components/schemas/Job" }
    Solution:
      type: object
      required: [feasible, mix, mix_cp, cost, currency, area_kind, area_m2, area_ci95_m2, target_area_m2, confidence,
                 constrained_area_m2, predicted, lower_bound, gap, proved_optimal, certificate, runner_up, marginals,
                 continuous, smallest_area_m2, tradeoff]
      properties:
        feasible: { type: boolean, description: "Whether any mix meets the target; when not, mix is the cheapest of the smallest area." }
        mix: { $ref: "#/components/schemas/LevelMix" }
        mix_cp: { type: object, additionalProperties: { type: number } }
        mix_cpk: { type: object, additionalProperties: { type: number }, description: "The Cpk of each chosen level that gives one." }
        held: { $ref: "#/components/schemas/QualityMix" }
        cost: { type: number }
        currency: { type: string }
        area_kind: { $ref: "#/components/schemas/AreaKind" }
        area_m2: { type: number, description: "Predicted by the surface, of area_kind." }
        area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        target_area_m2: { type: number }
        confidence: { type: [number, "null"] }
        constrained_area_m2: { type: number, description: "The area held to the target: the prediction or its upper confidence bound." }
        predicted:
          type: object
          required: [range_sd_m, drift_sd_m, paper_area_m2, paper_area_ci95_m2, ellipse95_area_m2, ellipse95_area_ci95_m2]
          properties:
            range_sd_m: { type: number }
            drift_sd_m: { type: number }
            correlation: { type: number, description: "Predicted range–drift correlation (0 on a Monte Carlo surface, which assumes it)." }
            paper_area_m2: { type: number }
            paper_area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
            ellipse95_area_m2: { type: number }
            ellipse95_area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        lower_bound: { type: [number, "null"], description: "null (infinite) when no mix meets the target." }
        gap: { type: [number, "null"], description: "null (infinite) when no mix meets the target." }
        proved_optimal: { type: boolean }
        certificate:
          type: object
          required: [method, lower_bound, gap, proved_optimal, root_bound, nodes_explored, relaxations_solved]
          properties:
            method: { type: string }
            lower_bound: { type: [number, "null"] }
            gap: { type: [number, "null"] }
            proved_optimal: { type: boolean }
            root_bound: { type: [number, "null"] }
            nodes_explored: { type: integer }
            relaxations_solved: { type: integer }
        runner_up:
          oneOf:
            - { type: "null" }
            - allOf:
                - { $ref: "#/components/schemas/NamedMix" }
                - { type: object, required: [margin], properties: { margin: { type: number } } }
        marginals:
          type: array
          items:
            type: object
            required: [step, from_level, to_level, extra_cost, area_saved_m2, cost_per_m2]
            properties:
              step: { type: string }
              from_level: { type: string }
              to_level: { type: [string, "null"] }
              extra_cost: { type: [number, "null"] }
              area_saved_m2: { type: [number, "null"] }
              cost_per_m2: { type: [number, "null"], description: "Currency per m² saved by one level up." }
        continuous:
          type: object
          required: [status, cp, cost, area_m2, curves]
          properties:
            status: { type: string }
            cp: { type: [object, "null"], additionalProperties: { type: number } }
            cost: { type: [number, "null"] }
            area_m2: { type: [number, "null"] }
            curves:
              type: object
              additionalProperties:
                type: object
                required: [alpha, beta, k]
                properties:
                  alpha: { type: number }
                  beta: { type: number }
                  k: { type: number }
        smallest_area_m2: { type: number }
        tradeoff:
          oneOf:
            - { type: "null" }
            - { type: array, items: { $ref: "#/components/schemas/NamedMix" } }
        surface_method: { $ref: "#/components/schemas/SurfaceMethod" }
        correction:
          type: object
          description: The surface's correction by confirming runs (absent on a first solve).
          required: [round, range_variance_scale, drift_variance_scale]
          properties:
            round: { type: integer }
            range_variance_scale: { type: number }
            drift_variance_scale: { type: number }
        contributions: { type: array, items: { $ref: "#/components/schemas/Contribution" } }
        sampling:
          type: object
          description: A Monte Carlo surface only - whether its sampling error could change the choice.
          required: [chosen_upper95_m2, runner_up_could_overtake, cheaper_could_qualify]
          properties:
            chosen_upper95_m2: { type: number }
            runner_up_could_overtake: { type: boolean }
            cheaper_could_qualify: { type: boolean }
    Job:
      type: object
      required: [id, evaluation_id, state, samples_total, samples_done, attempts, created_at, progress]
      properties:
        id: { type: integer }
        evaluation_id: { type: integer }
        state: { type: string, enum: [queued, running, done, failed, cancelled] }
        samples_total: { type: integer }
        samples_done: { type: integer }
        attempts: { type: integer }
        error: { type: [string, "null"] }
        created_at: { type: string }
        started_at: { type: [string, "null"] }
        finished_at: { type: [string, "null"] }
        progress: { type: number, minimum: 0, maximum: 1 }
        seconds_left: { type: [number, "null"] }
    Accepted:
      type: object
      required: [evaluation_id, job]
      properties:
        evaluation_id: { type: integer }
        job: { $ref: "#/components/schemas/Job" }
    AxisStats:
      type: object
      required: [mean_m, sd_m, sd_ci95_m, pi95_m, skewness, excess_kurtosis]
      properties:
        mean_m: { type: number }
        sd_m: { type: number }
        sd_ci95_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        pi95_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        skewness: { type: number }
        excess_kurtosis: { type: number }
        shapiro_w: { type: [number, "null"] }
        shapiro_p: { type: [number, "null"] }
    Dispersion:
      type: object
      required: [n, range, drift, correlation, correlation_p, area_m2, area_ci95_m2, ellipse95_area_m2]
      properties:
        n: { type: integer }
        range: { $ref: "#/components/schemas/AxisStats" }
        drift: { $ref: "#/components/schemas/AxisStats" }
        correlation: { type: number }
        correlation_p: { type: number }
        area_m2: { type: number, description: "The paper's area: pi/4 times the two prediction-interval widths." }
        area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        ellipse95_area_m2: { type: number, description: "The probability-calibrated 95 % ellipse." }
    Impact:
      type: object
      required: [sample, range_m, drift_m, time_s]
      properties:
        sample: { type: integer }
        range_m: { type: number }
        drift_m: { type: number }
        time_s: { type: number }
    Evaluation:
      type: object
      required: [id, state, created_at, request, job, result, impacts]
      properties:
        id: { type: integer }
        state: { type: string, enum: [queued, running, done, failed, cancelled, unknown] }
        created_at: { type: string }
        request: { type: object }
        job:
          oneOf:
            - { $ref: "#/components/schemas/Job" }
            - { type: "null" }
        result:
          oneOf:
            - type: object
              required: [mix, samples, seed, qe_deg, ideal, dispersion, characteristics]
              properties:
                mix: { $ref: "#/components/schemas/QualityMix" }
                characteristics: { type: array, items: { $ref: "#/components/schemas/CharacteristicReport" } }
                samples: { type: integer }
                seed: { type: integer }
                qe_deg: { type: number }
                ideal: { type: object, required: [time_s, range_m, drift_m, speed_m_s] }
                dispersion: { $ref: "#/components/schemas/Dispersion" }
            - { type: "null" }
        impacts:
          oneOf:
            - { type: array, items: { $ref: "#/components/schemas/Impact" } }
            - { type: "null" }
