openapi: 3.0.3
info:
  title: bblib behavior-library server
  version: "1"
  description: |
    The HTTP/JSON API of bblib (SPEC section 5). JSON in and out, UTF-8. Every error is
    `{"error": {"code", "message", "details"}}`; `details.field` names the offending field as a
    JSON pointer, `details.index` the element of a batch. A refused request changes nothing.
    Writes (POST, DELETE; not the query) need the bearer token given with `--token`, reads the
    one given with `--read-token` (the write token also grants reads). Bodies are capped at
    8 MiB (256 MiB for import) and must carry a Content-Length (no chunked or compressed bodies).
servers:
  - url: http://127.0.0.1:8080
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    casebase:
      name: cb
      in: path
      required: true
      schema: {type: string}
    name:
      name: name
      in: path
      required: true
      schema: {type: string}
  responses:
    Error:
      description: an error (the one error body)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
  schemas:
    Error:
      type: object
      required: [error]
      properties:
        error:
          type: object
          required: [code, message, details]
          properties:
            code: {type: string, example: unprocessable}
            message: {type: string}
            details:
              type: object
              additionalProperties: {type: string}
    Counts:
      type: object
      properties:
        behaviors: {type: integer}
        configurations: {type: integer}
        contexts: {type: integer}
        evaluations: {type: integer}
        experiences: {type: integer}
        aggregates: {type: integer}
        failures: {type: integer}
    StateFeature:
      type: object
      required: [name, unit, min, max, step]
      properties:
        name: {type: string}
        unit: {type: string}
        min: {type: number}
        max: {type: number}
        step: {type: number, description: "discretization step (> 0)"}
        weight: {type: number, default: 1}
        aliases: {type: array, items: {type: string}}
    PerformanceFeature:
      type: object
      required: [name, unit, min, max, kind]
      properties:
        name: {type: string}
        unit: {type: string}
        min: {type: number}
        max: {type: number}
        kind: {type: string, enum: [action, meta]}
        optimum: {type: string, enum: [min, max], description: "meta features only"}
        aliases: {type: array, items: {type: string}}
    Parameter:
      type: object
      required: [name, unit, min, max]
      properties:
        name: {type: string, example: walking_speed.SpeedX}
        unit: {type: string}
        min: {type: number}
        max: {type: number}
    Schema:
      type: object
      required: [name, state_features, performance_features]
      properties:
        name: {type: string}
        state_features: {type: array, items: {$ref: "#/components/schemas/StateFeature"}}
        performance_features: {type: array, items: {$ref: "#/components/schemas/PerformanceFeature"}}
        parameters: {type: array, items: {$ref: "#/components/schemas/Parameter"}}
    Behavior:
      type: object
      required: [name, type]
      properties:
        name: {type: string}
        type: {type: string, enum: [parameter, graph]}
        parameters: {type: object, description: "nested map of numbers (type parameter)"}
        graph: {type: object, description: "a Bagel graph in either dialect (type graph)"}
        aliases: {type: array, items: {type: string}}
    Configuration:
      type: object
      required: [name, behaviors]
      properties:
        name: {type: string}
        topology: {type: string, nullable: true, description: "a graph behavior's name"}
        merge_type: {type: string, enum: [wta, weighted], default: wta}
        behaviors:
          type: object
          additionalProperties: {type: number}
          description: "parameter behavior name -> weight"
        definitions:
          type: array
          items: {$ref: "#/components/schemas/Behavior"}
          description: "only inline in an experience: behaviors the configuration needs"
    Experience:
      type: object
      required: [experience_id, configuration, setup, state, performance]
      properties:
        experience_id: {type: string, description: "chosen by the client; retries reuse it"}
        configuration:
          description: "a configuration name, or an inline configuration with definitions"
          oneOf:
            - {type: string}
            - {$ref: "#/components/schemas/Configuration"}
        setup: {type: string, example: sim}
        source: {type: string, example: op3}
        outcome: {type: string, enum: [ok, failure], default: ok}
        state:
          type: object
          description: "every state feature: a number or {value}"
        performance:
          type: object
          description: "every performance feature: a number (std 0) or {mean, std}"
    ExperienceBatch:
      type: object
      required: [experiences]
      properties:
        experiences:
          type: array
          maxItems: 10000
          items: {$ref: "#/components/schemas/Experience"}
    Evaluation:
      type: object
      properties:
        configuration: {type: string}
        configuration_hash: {type: string}
        setup: {type: string}
        context: {type: object, description: "feature -> bin center"}
        n: {type: integer}
        failures: {type: integer}
        performance:
          type: object
          description: "feature -> {mean, std, cycle_std, unit, n}"
    RecordReport:
      type: object
      required: [evaluations, stored, duplicates]
      properties:
        evaluations: {type: array, items: {$ref: "#/components/schemas/Evaluation"}}
        stored: {type: integer}
        duplicates: {type: integer}
    Query:
      type: object
      properties:
        state: {type: object, description: "feature -> number or {value, weight}"}
        task: {type: object, description: "feature -> number or {value, weight} (meta: weight only targets the optimum)"}
        setups: {type: array, items: {type: string}}
        prefer_real: {type: boolean, default: true}
        k: {type: integer, default: 5}
        min_relative_similarity: {type: number, default: 0}
        missing: {type: string, enum: [safe, curious], default: safe}
        criticize: {type: boolean, default: true}
        max_failure_rate: {type: number, default: 0.2}
        ballpark: {type: string, enum: [best, random, weighted, average], default: best}
        seed: {type: integer, default: 0}
    Answer:
      type: object
      properties:
        choice: {type: object, nullable: true}
        similarity: {type: number}
        predicted: {type: object}
        candidates: {type: array, items: {type: object}}
        rejected: {type: array, items: {type: object}}
        explain: {type: object}
        reason: {type: string}
    PutReport:
      type: object
      properties:
        name: {type: string}
        hash: {type: string}
        created: {type: boolean}
security:
  - bearer: []
paths:
  /v1/health:
    get:
      summary: liveness, the library's UUID, schema version and counts; "database" is "ok"
      responses:
        "200": {description: ok}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "503":
          description: >-
            the library's database (PostgreSQL) is unreachable: the error body with
            details.database "unavailable" and a Retry-After header; queries are still
            answered from the in-memory snapshot
          headers:
            Retry-After: {schema: {type: integer}}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Error"}
  /metrics:
    get:
      summary: Prometheus metrics (text format 0.0.4)
      description: >-
        Requests by route, method and status; request latency by route; group-commit batch
        sizes and commit durations; the library's counts by case base
        (bblib_library_experiences and the other counts of /v1/health) and bblib_library_up.
        docs/server.md lists every series.
      responses:
        "200":
          description: metrics
          content:
            text/plain: {schema: {type: string}}
        "401": {$ref: "#/components/responses/Error"}
  /v1/casebases:
    get:
      summary: the case bases with their counts
      responses:
        "200": {description: ok}
        "401": {$ref: "#/components/responses/Error"}
    post:
      summary: create a case base from its schema
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Schema"}
      responses:
        "201": {description: created}
        "400": {$ref: "#/components/responses/Error"}
        "401": {$ref: "#/components/responses/Error"}
        "403": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: a case base's schema and counts
      responses:
        "200": {description: ok}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/features:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: grow the schema by one state or performance feature (existing ones never change)
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              properties:
                state_feature: {$ref: "#/components/schemas/StateFeature"}
                performance_feature: {$ref: "#/components/schemas/PerformanceFeature"}
      responses:
        "201": {description: "the grown schema"}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/behaviors:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: every behavior
      responses:
        "200": {description: ok}
        "404": {$ref: "#/components/responses/Error"}
    post:
      summary: add a behavior (idempotent; a known name with other content is a conflict)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Behavior"}
      responses:
        "200": {description: already known}
        "201": {description: created}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/behaviors/{name}:
    parameters: [{$ref: "#/components/parameters/casebase"}, {$ref: "#/components/parameters/name"}]
    get:
      summary: one behavior
      responses:
        "200": {description: ok}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/configurations:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: every configuration
      responses:
        "200": {description: ok}
        "404": {$ref: "#/components/responses/Error"}
    post:
      summary: add a configuration (its behaviors must be known)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Configuration"}
      responses:
        "200": {description: already known}
        "201": {description: created}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/configurations/{name}:
    parameters: [{$ref: "#/components/parameters/casebase"}, {$ref: "#/components/parameters/name"}]
    get:
      summary: one configuration
      responses:
        "200": {description: ok}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/experiences:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: record one experience or a batch (all or nothing), acknowledged after commit
      requestBody:
        required: true
        content:
          application/json:
            schema:
              oneOf:
                - {$ref: "#/components/schemas/Experience"}
                - {$ref: "#/components/schemas/ExperienceBatch"}
      responses:
        "200":
          description: every experience was a duplicate (already stored with the same content)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecordReport"}
        "201":
          description: stored
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecordReport"}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "411": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "415": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
        "503": {$ref: "#/components/responses/Error"}
    delete:
      summary: forget a source's contributions and recompute what they touched
      parameters:
        - {name: source, in: query, required: true, schema: {type: string}}
      responses:
        "200": {description: ok}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/query:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: case-based reasoning (SPEC section 4)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Query"}
      responses:
        "200":
          description: the answer (choice null with a reason when no candidate survives)
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Answer"}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/evaluations:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: evaluations, paged (next_offset when there may be more)
      parameters:
        - {name: setup, in: query, schema: {type: string}}
        - {name: configuration, in: query, schema: {type: string}}
        - {name: offset, in: query, schema: {type: integer, minimum: 0}}
        - {name: limit, in: query, schema: {type: integer, minimum: 0, maximum: 10000}}
      responses:
        "200": {description: ok}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/stats:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: maturity statistics (SPEC section 6, docs/maturity.md)
      description: |
        Counts (the case base's and the selection's), counts per setup and per source, a
        histogram per state feature, box plots of the action and the meta features, coverage,
        confidence, the share of contexts known only from simulation, action gaps, the most
        visited contexts and the growth curve. The filters `setup` (sim admits sim:*) and
        `source` select contributions.
      parameters:
        - {name: setup, in: query, schema: {type: string}}
        - {name: source, in: query, schema: {type: string}}
        - {name: min_n, in: query, schema: {type: integer, minimum: 1, default: 5}}
        - {name: top, in: query, schema: {type: integer, minimum: 0, maximum: 1000, default: 10}}
      responses:
        "200": {description: ok}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/plots/{name}:
    parameters:
      - {$ref: "#/components/parameters/casebase"}
      - {$ref: "#/components/parameters/name"}
    get:
      summary: an SVG plot of the case base's maturity (drawn by report/)
      description: |
        `name` is growth.svg, boxplot-action.svg, boxplot-meta.svg, coverage.svg (over the state
        features `x` and `y`, default the first two) or histogram-FEATURE.svg. The filters and
        options of the stats route apply.
      parameters:
        - {name: setup, in: query, schema: {type: string}}
        - {name: source, in: query, schema: {type: string}}
        - {name: x, in: query, schema: {type: string}}
        - {name: y, in: query, schema: {type: string}}
      responses:
        "200":
          description: a standalone SVG document
          content:
            image/svg+xml: {schema: {type: string}}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /:
    get:
      summary: the dashboard (HTML; no token needed, it holds no data and reads the API)
      security: []
      responses:
        "200":
          description: the page
          content:
            text/html: {schema: {type: string}}
  /dashboard.js:
    get:
      summary: the dashboard's script
      security: []
      responses:
        "200":
          description: the script
          content:
            text/javascript: {schema: {type: string}}
  /dashboard.css:
    get:
      summary: the dashboard's style sheet
      security: []
      responses:
        "200":
          description: the style sheet
          content:
            text/css: {schema: {type: string}}
  /v1/casebases/{cb}/import:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: import a bblib library document (JSON or YAML) of this case base
      requestBody:
        required: true
        content:
          application/json: {schema: {type: object}}
      responses:
        "200": {description: ok}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
        "409": {$ref: "#/components/responses/Error"}
        "413": {$ref: "#/components/responses/Error"}
        "422": {$ref: "#/components/responses/Error"}
  /v1/casebases/{cb}/export:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: the case base as a library document (deterministic)
      parameters:
        - {name: format, in: query, schema: {type: string, enum: [json, yaml]}}
      responses:
        "200": {description: ok}
        "400": {$ref: "#/components/responses/Error"}
        "404": {$ref: "#/components/responses/Error"}
