openapi: 3.0.3
info:
  title: bblib behavior-library server
  version: "1"
  description: |
    The HTTP/JSON API of bblib (SPEC section 5). JSON in and out, UTF-8. Every error is
    `{"error": {"code", "message", "details"}}`; `details.field` names the offending field as a
    JSON pointer, `details.index` the element of a batch. A refused request changes nothing.

    Checks made from the headers, before a body is read, in this order (each operation lists
    the statuses they can give, through the shared responses below):
    1. Host (DNS rebinding protection): the Host header, with the bound port or none, must be
       "localhost", the bound host, a value given with --allow-host, and with a loopback bind
       127.0.0.1 or [::1], with a wildcard or public bind any IP literal: 403 forbidden_host
       otherwise. The dashboard's assets are checked too.
    2. Route: an unknown path is a 404 not_found; a known path with another method is a 405
       method_not_allowed with an Allow header listing the path's methods (HEAD is served as GET).
    3. Read-only: with --read-only every write (POST and DELETE, not the query) is a 403
       read_only.
    4. Token: writes (POST and DELETE; the query is a read) need the bearer token given with
       `--token`, reads the one given with `--read-token` (the write token also grants reads);
       a route needs no token when its option is not set. A missing Authorization header or
       another scheme is a 401 unauthorized with `WWW-Authenticate: Bearer`, a wrong token a 403
       forbidden. The dashboard's page, script and style sheet need no token.
    5. Body framing: a Transfer-Encoding (chunked bodies) or a POST without Content-Length is a
       411; a Content-Encoding other than identity (compressed bodies) is a 415, and so is a POST
       whose Content-Type is not application/json (import also takes application/yaml,
       application/x-yaml, text/yaml and text/x-yaml); a malformed Content-Length is a 400; a
       Content-Length over the route's cap (`--max-body`, 8 MiB by default; import 256 MiB or
       `--max-body` when larger; GET routes have the same cap) is a 413. Such an answer closes
       the connection (the body is never read). A GET, HEAD or OPTIONS that declares a body (a
       Content-Length other than 0, or a Transfer-Encoding) is a 400 bad_body and closes the
       connection too: such bodies are never read, and must not be taken for the next request.
    Before these, cpp-httplib answers a request line over 8192 bytes with 414, a request it
    cannot parse (a header line over its limit, for one) with 400, and a Range header it cannot
    parse with 416; each of these closes the connection (a body would be left unread). Requests
    may be pipelined: each is answered in turn. With --cors-origin, OPTIONS on any path is a 204 preflight answer
    (Access-Control-Allow-Origin, -Methods, -Headers) after the Host check; without it OPTIONS
    is a 405 like any other method a path does not serve. HEAD is answered as GET.
    Then the route's own checks: 400 for malformed JSON, wrong types and non-finite numbers;
    422 for well-formed bodies that break the schema or name unknown things; 404 for an unknown
    case base or named resource in the path; 409 for a conflict. 500 is an internal failure
    (its text is logged, never sent); 503 (with Retry-After) is a write while the server shuts
    down, or the library's database (PostgreSQL) unreachable.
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
  headers:
    Connection:
      description: "close when the request's body was refused unread, and on every answer cpp-httplib makes itself (400, 413, 414, 416)"
      schema: {type: string}
  responses:
    BadRequest:
      description: >-
        code invalid_argument: malformed JSON, a wrong type, a non-finite number, a bad query
        parameter (details.field names it); bad_body: a malformed Content-Length, or a GET,
        HEAD or OPTIONS that declares a body; bad_request: a request cpp-httplib cannot parse
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Unauthorized:
      description: "code unauthorized: no Authorization header, or not the Bearer scheme"
      headers:
        WWW-Authenticate: {schema: {type: string, enum: [Bearer]}}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Forbidden:
      description: >-
        code forbidden: the token is not valid for this route; read_only: a write on a
        --read-only server; forbidden_host: the Host header does not name this server
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    NotFound:
      description: "code not_found: an unknown case base, behavior, configuration or plot"
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    MethodNotAllowed:
      description: "code method_not_allowed: the path is served, not with this method"
      headers:
        Allow:
          description: "the path's methods, e.g. GET, POST"
          schema: {type: string}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Conflict:
      description: >-
        code conflict: a known name or experience_id with other content
        (details.field, details.index in a batch)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    LengthRequired:
      description: >-
        code bad_body: a Transfer-Encoding (chunked) body, or a POST without Content-Length
      headers:
        Connection: {$ref: "#/components/headers/Connection"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    TooLarge:
      description: >-
        code too_large: the Content-Length is over the route's cap (--max-body, 8 MiB by
        default; import 256 MiB or --max-body when larger)
      headers:
        Connection: {$ref: "#/components/headers/Connection"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    UriTooLong:
      description: >-
        code bad_request: the request line is over 8192 bytes (a long query string); answered
        by cpp-httplib before any other check; closes the connection
      headers:
        Connection: {$ref: "#/components/headers/Connection"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    RangeNotSatisfiable:
      description: >-
        code bad_request: a Range header cpp-httplib cannot parse (the API serves no byte
        ranges: a Range header it can parse is ignored); the connection closes
      headers:
        Connection: {$ref: "#/components/headers/Connection"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    UnsupportedMediaType:
      description: >-
        code bad_body: a Content-Encoding (compressed body), or a POST whose Content-Type is not
        application/json (import: or a YAML type)
      headers:
        Connection: {$ref: "#/components/headers/Connection"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Unprocessable:
      description: >-
        code unprocessable: a well-formed body that breaks the schema or names unknown things
        (features, configurations, behaviors); details.field (and details.index in a batch)
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Internal:
      description: "code internal: an internal failure (the detail is logged, not sent)"
      content:
        application/json:
          schema: {$ref: "#/components/schemas/Error"}
    Unavailable:
      description: >-
        code unavailable: a write while the server shuts down, or the library's database
        (PostgreSQL) unreachable (/v1/health: details.database "unavailable"; queries are still
        answered from the in-memory snapshot)
      headers:
        Retry-After: {schema: {type: integer}}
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
      required: [behaviors, configurations, contexts, evaluations, experiences, aggregates,
                 failures]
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
      required: [name, min, max, step]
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
      required: [name, min, max, kind]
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
      required: [name, min, max]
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
        parameters:
          type: object
          description: "nested map of numbers (required with type parameter)"
        graph:
          type: object
          description: "a Bagel graph in either dialect (required with type graph)"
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
      required: [configuration, setup, context, n, failures]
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
        task:
          type: object
          description: "feature -> number or {value, weight} (meta: weight only targets the optimum)"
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
      required: [choice, similarity, predicted, candidates, rejected]
      properties:
        choice:
          type: object
          nullable: true
          description: "the chosen configuration (null with a reason when no candidate survives)"
          required: [configuration, topology, merge_type, behaviors, parameters]
          properties:
            configuration: {type: string}
            topology: {type: string, nullable: true}
            merge_type: {type: string}
            behaviors: {type: object, additionalProperties: {type: number}}
            parameters: {type: object}
        similarity: {type: number}
        predicted:
          type: object
          description: "performance feature -> {mean, std, cycle_std, unit}"
          additionalProperties:
            type: object
            required: [mean, std, cycle_std, unit]
        candidates:
          type: array
          items:
            type: object
            required: [configuration, similarity, state_similarity, task_similarity, evaluation]
            properties:
              configuration: {type: string}
              similarity: {type: number}
              state_similarity: {type: number}
              task_similarity: {type: number}
              evaluation:
                type: object
                required: [setup, n, failures, context]
        rejected:
          type: array
          items:
            type: object
            required: [configuration, similarity, reason]
        explain: {type: object}
        reason: {type: string, description: "why choice is null"}
    Health:
      type: object
      required: [status, database, library, schema_version, casebases]
      properties:
        status: {type: string, enum: [ok]}
        database: {type: string, enum: [ok]}
        library: {type: string, description: "the library's UUID"}
        schema_version: {type: integer}
        casebases:
          type: object
          description: "case base name -> its counts"
          additionalProperties: {$ref: "#/components/schemas/Counts"}
    CaseBaseList:
      type: object
      required: [casebases]
      properties:
        casebases:
          type: array
          items:
            type: object
            required: [name, counts]
            properties:
              name: {type: string}
              counts: {$ref: "#/components/schemas/Counts"}
    CaseBaseDetail:
      type: object
      required: [schema, counts]
      properties:
        schema: {$ref: "#/components/schemas/Schema"}
        counts: {$ref: "#/components/schemas/Counts"}
    FeatureAddition:
      description: exactly one of state_feature and performance_feature
      oneOf:
        - type: object
          required: [state_feature]
          properties:
            state_feature: {$ref: "#/components/schemas/StateFeature"}
        - type: object
          required: [performance_feature]
          properties:
            performance_feature: {$ref: "#/components/schemas/PerformanceFeature"}
    BehaviorList:
      type: object
      required: [behaviors]
      properties:
        behaviors: {type: array, items: {$ref: "#/components/schemas/Behavior"}}
    ConfigurationList:
      type: object
      required: [configurations]
      properties:
        configurations: {type: array, items: {$ref: "#/components/schemas/Configuration"}}
    PutReport:
      type: object
      required: [name, hash, created]
      properties:
        name: {type: string}
        hash: {type: string, description: "content address"}
        created: {type: boolean}
    ForgetReport:
      type: object
      required: [experiences_removed, aggregates_removed, evaluations_recomputed,
                 evaluations_removed, evaluations]
      properties:
        experiences_removed: {type: integer}
        aggregates_removed: {type: integer}
        evaluations_recomputed: {type: integer}
        evaluations_removed: {type: integer}
        evaluations: {type: array, items: {$ref: "#/components/schemas/Evaluation"}}
    EvaluationPage:
      type: object
      required: [evaluations, offset, limit]
      properties:
        evaluations: {type: array, items: {$ref: "#/components/schemas/Evaluation"}}
        offset: {type: integer}
        limit: {type: integer}
        next_offset: {type: integer, description: "present when the page is full"}
    Stats:
      type: object
      description: "the maturity report (docs/maturity.md lists its members)"
    LibraryDocument:
      type: object
      required: [format, version]
      properties:
        format: {type: string, description: "the bblib library document marker"}
        version: {type: integer, minimum: 1}
        casebases:
          type: array
          items:
            type: object
            description: "schema, behaviors, configurations, experiences, aggregates"
    ImportReport:
      type: object
      required: [behaviors_added, configurations_added, contexts_added, evaluations_added,
                 experiences_added, aggregates_added, duplicates, renames, evaluations]
      properties:
        behaviors_added: {type: integer}
        configurations_added: {type: integer}
        contexts_added: {type: integer}
        evaluations_added: {type: integer}
        experiences_added: {type: integer}
        aggregates_added: {type: integer}
        duplicates: {type: integer}
        renames: {type: array, items: {type: string}}
        evaluations: {type: array, items: {$ref: "#/components/schemas/Evaluation"}}
security:
  - bearer: []
paths:
  /v1/health:
    get:
      summary: liveness, the library's UUID, schema version and counts; "database" is "ok"
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /metrics:
    get:
      summary: Prometheus metrics (text format 0.0.4)
      responses:
        "200":
          description: >-
            the series of docs/server.md: requests, latencies, group commits, the library's
            counts and how its commits are made durable, bblib_library_synchronous{mode="full"} 1
          content:
            text/plain:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
  /v1/casebases:
    get:
      summary: the case bases with their counts
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CaseBaseList"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
    post:
      summary: create a case base from its schema
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Schema"}
      responses:
        "201":
          description: "created: the stored schema"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schema"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: a case base's schema and counts
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/CaseBaseDetail"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/features:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: grow the schema by one state or performance feature (existing ones never change)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/FeatureAddition"}
      responses:
        "201":
          description: "the grown schema"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Schema"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/behaviors:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: every behavior
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/BehaviorList"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
    post:
      summary: add a behavior (idempotent; a known name with other content is a conflict)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Behavior"}
      responses:
        "200":
          description: "already known (same content)"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PutReport"}
        "201":
          description: "created"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PutReport"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/behaviors/{name}:
    parameters: [{$ref: "#/components/parameters/casebase"}, {$ref: "#/components/parameters/name"}]
    get:
      summary: one behavior
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Behavior"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/configurations:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: every configuration
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ConfigurationList"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
    post:
      summary: add a configuration (its behaviors must be known)
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Configuration"}
      responses:
        "200":
          description: "already known (same content)"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PutReport"}
        "201":
          description: "created"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/PutReport"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/configurations/{name}:
    parameters: [{$ref: "#/components/parameters/casebase"}, {$ref: "#/components/parameters/name"}]
    get:
      summary: one configuration
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Configuration"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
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
          description: "every experience was a duplicate (already stored with the same content)"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecordReport"}
        "201":
          description: "stored"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/RecordReport"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
    delete:
      summary: forget a source's contributions and recompute what they touched
      parameters:
        - {name: source, in: query, required: true, schema: {type: string, minLength: 1}}
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ForgetReport"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/query:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: case-based reasoning (SPEC section 4)
      description: a read (the read token), answered from the in-memory snapshot
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/Query"}
      responses:
        "200":
          description: "the answer (choice null with a reason when no candidate survives)"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Answer"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
  /v1/casebases/{cb}/evaluations:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: evaluations, paged (next_offset when there may be more)
      parameters:
        - {name: setup, in: query, schema: {type: string}}
        - {name: configuration, in: query, schema: {type: string}}
        - {name: offset, in: query, schema: {type: integer, minimum: 0, default: 0}}
        - {name: limit, in: query, schema: {type: integer, minimum: 0, maximum: 10000, default: 1000}}
      responses:
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/EvaluationPage"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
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
        "200":
          description: "ok"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Stats"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/plots/{name}:
    parameters: [{$ref: "#/components/parameters/casebase"}, {$ref: "#/components/parameters/name"}]
    get:
      summary: an SVG plot of the case base's maturity (drawn by report/)
      description: |
        `name` is growth.svg, boxplot-action.svg, boxplot-meta.svg, coverage.svg (over the state
        features `x` and `y`, default the first two) or histogram-FEATURE.svg (404 for any other
        name). The filters and options of the stats route apply; an unknown `x` or `y` is a 422.
      parameters:
        - {name: setup, in: query, schema: {type: string}}
        - {name: source, in: query, schema: {type: string}}
        - {name: min_n, in: query, schema: {type: integer, minimum: 1, default: 5}}
        - {name: top, in: query, schema: {type: integer, minimum: 0, maximum: 1000, default: 10}}
        - {name: x, in: query, schema: {type: string}}
        - {name: y, in: query, schema: {type: string}}
      responses:
        "200":
          description: "a standalone SVG document"
          content:
            image/svg+xml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /:
    get:
      summary: the dashboard (HTML; no token needed, it holds no data and reads the API)
      security: []
      responses:
        "200":
          description: "the page"
          content:
            text/html:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
  /dashboard.js:
    get:
      summary: the dashboard's script
      security: []
      responses:
        "200":
          description: "the script"
          content:
            text/javascript:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
  /dashboard.css:
    get:
      summary: the dashboard's style sheet
      security: []
      responses:
        "200":
          description: "the style sheet"
          content:
            text/css:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
  /v1/casebases/{cb}/import:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    post:
      summary: import a bblib library document (JSON or YAML) of this case base
      description: |
        The document's case bases must all be this one (422 otherwise). Behaviors and
        configurations are added by content (a known name with other content is renamed, the
        renames are reported); an experience or aggregate already stored with other content is a
        409. The body cap is 256 MiB.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: "#/components/schemas/LibraryDocument"}
          application/yaml:
            schema: {$ref: "#/components/schemas/LibraryDocument"}
          application/x-yaml:
            schema: {$ref: "#/components/schemas/LibraryDocument"}
          text/yaml:
            schema: {$ref: "#/components/schemas/LibraryDocument"}
          text/x-yaml:
            schema: {$ref: "#/components/schemas/LibraryDocument"}
      responses:
        "200":
          description: "what was added"
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ImportReport"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "422": {$ref: "#/components/responses/Unprocessable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/casebases/{cb}/export:
    parameters: [{$ref: "#/components/parameters/casebase"}]
    get:
      summary: the case base as a library document (deterministic)
      parameters:
        - {name: format, in: query, schema: {type: string, enum: [json, yaml], default: json}}
      responses:
        "200":
          description: the library document, JSON or (format=yaml) YAML
          content:
            application/json:
              schema: {$ref: "#/components/schemas/LibraryDocument"}
            application/yaml:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "403": {$ref: "#/components/responses/Forbidden"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/TooLarge"}
        "414": {$ref: "#/components/responses/UriTooLong"}
        "415": {$ref: "#/components/responses/UnsupportedMediaType"}
        "416": {$ref: "#/components/responses/RangeNotSatisfiable"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Unavailable"}
