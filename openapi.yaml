openapi: 3.1.0
info:
  title: tolplan
  version: 0.1.0
  description: >
    Tolerance-allocation service for rocket manufacturing. A quality mix (a Cp per manufacturing step)
    is evaluated by a Monte Carlo of imperfect rockets flown by the G6DOF model; the work runs as
    durable jobs and the results are stored in SQLite (a file, the default) or PostgreSQL (`serve --db
    postgres://…`, with `tolplan worker` processes on other machines sharing its job table). With an API token configured, every route but
    /api/health, /api/openapi.yaml and /api/docs needs `Authorization: Bearer <token>`. Every error is an RFC 9457 problem (`application/problem+json`, schema `Problem`), axum's own
    refusals (a bad path id, a method a route does not take, an unknown route) included.
tags:
  - { name: service, description: "Health, this document and its page." }
  - { name: rockets, description: "Rocket designs: the reference and your own, with their characteristics." }
  - { name: imports, description: "Files in other tools' formats read into ours and answered, never stored: a motor's thrust curve (RASP .eng or CSV)." }
  - { name: cost tables, description: "What each quality level of each characteristic costs, in versions." }
  - { name: measurement sets, description: "Measured parts per design, in versions, each with its capability report (Cp, Cpk with intervals, control charts, checks); a mix or a goal may take a characteristic's quality from one." }
  - { name: evaluations, description: "A Monte Carlo run of one quality mix: statistics and impacts." }
  - { name: surfaces, description: "Dispersion surfaces: each characteristic's share of the variances." }
  - { name: optimisations, description: "Goals: the cheapest mix for a target area, proved, confirmed, re-solved." }
  - { name: jobs, description: "The background runs behind evaluations and surfaces." }
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []
paths:
  /api/health:
    get:
      operationId: health
      tags: [service]
      summary: Liveness, database and queue depth
      security: []
      responses:
        "200":
          description: The service answers.
          content:
            application/json:
              example: {"database": true, "queue_depth": 0, "status": "ok"}
              schema: { $ref: "#/components/schemas/Health" }
  /api/openapi.yaml:
    get:
      operationId: getOpenApi
      tags: [service]
      summary: This document, as built into the server
      security: []
      responses:
        "200":
          description: The OpenAPI document.
          content:
            application/yaml:
              example: "openapi: 3.1.0\ninfo:\n  title: tolplan\n..."
              schema: { type: string }
  /api/schemas/design.json:
    get:
      operationId: getDesignSchema
      tags: [service]
      summary: The design format as a JSON Schema
      description: >
        The JSON Schema (draft 2020-12) of a rocket design document, generated from the server's
        own types: every field's description (with its unit and frame), its allowed values and
        ranges, and the reference design as an example. The design editor of the page reads it.
      security: []
      responses:
        "200":
          description: The schema.
          content:
            application/schema+json:
              schema: { type: object, required: [$schema, properties, $defs] }
              example:
                $schema: https://json-schema.org/draft/2020-12/schema
                $id: /api/schemas/design.json
                title: RocketDesign
                type: object
                properties:
                  length_m: { type: number, format: double, description: "Overall length from the nose tip to the tail, m. Every station lies in [0, length_m]." }
                $defs: {}
  /api/docs:
    get:
      operationId: getApiDocs
      tags: [service]
      summary: This document in a browser (Swagger UI, built into the server)
      description: >
        An HTML page rendering /api/openapi.yaml with the Swagger UI built into the server (its
        files under /vendor/swagger-ui/); it loads nothing from elsewhere. "Try it out" sends its
        requests to the server that served the page.
      security: []
      parameters:
        - { name: If-None-Match, in: header, required: false, schema: { type: string }, description: "The page's ETag held already: 304 without a body." }
      responses:
        "200":
          description: "The page (Cache-Control: no-cache, since it changes with the server)."
          headers:
            ETag: { description: "Strong; the page's content hash.", schema: { type: string } }
          content:
            text/html:
              example: "<!doctype html>\n<html lang=\"en\">\n..."
              schema: { type: string }
        "304":
          description: The page named by If-None-Match; no body.
          headers:
            ETag: { description: "The page's tag.", schema: { type: string } }
  /api/rockets:
    get:
      operationId: listRockets
      tags: [rockets]
      summary: Stored rocket designs, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorRockets"
      responses:
        "200":
          description: Every stored design (id, name, time).
          content:
            application/json:
              example: {"next": null, "rockets": [{"created_at": "2026-12-18T11:21:25.974Z", "id": 1, "name": "my 122 mm rocket"}]}
              schema: { $ref: "#/components/schemas/RocketList" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createRocket
      tags: [rockets]
      summary: Validate and store a rocket design
      requestBody:
        required: true
        content:
          application/json:
            example: {"design": {"aerodynamics": {"cl_delta_per_rad": [5.0, 5.0, 5.8, 6.5, 7.2, 8.0, 8.0], "clp": [-9.0, -9.0, -10.0, -11.0, -12.0, -13.0, -13.0], "cm_alpha_dot": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "cm_alpha_per_rad": [-30.0, -30.0, -36.0, -42.0, -46.0, -50.0, -50.0], "cmq": [-1100.0, -1100.0, -1200.0, -1300.0, -1400.0, -1500.0, -1500.0], "cn_alpha_per_rad": [6.0, 6.0, 6.6, 7.2, 7.6, 8.0, 8.0], "cn_delta_warhead_per_rad": [2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0], "drag_form_factor": 1.444077, "drag_law": {"cx": [0.157, 0.157, 0.158, 0.158, 0.16, 0.19, 0.325, 0.378, 0.385, 0.381, 0.371, 0.361, 0.351, 0.342, 0.332, 0.324, 0.316, 0.309, 0.303, 0.297, 0.292, 0.287, 0.283, 0.279, 0.277, 0.273, 0.27, 0.265, 0.26], "mach": [0.0, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1, 2.2, 2.3, 2.4, 2.5, 2.6, 2.7, 2.8, 2.9, 3.0, 3.2, 3.6], "name": "1943 law (cx43)"}, "fin_cant_deg": 1.0, "mach": [0.0, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0], "moment_reference_station_m": 1.34, "warhead_force_station_m": 0.17}, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case", "explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}, {"kind": "part_tilt", "label": "Propellant grain in the chamber (δ_P)", "lsl": -0.33, "name": "propellant", "parts": ["propellant_grain"], "pivot_station_m": 0.78, "unit": "deg", "usl": 0.33}, {"kind": "thrust_tilt", "label": "Nozzle: thrust axis (δ_N)", "lsl": -0.1146, "name": "nozzle", "unit": "deg", "usl": 0.1146}], "launcher": {"groove_lead_m": 16.56, "tube_travel_m": 3.0}, "length_m": 2.87, "motor": {"burn_time_s": 1.88, "nozzle_exit_radius_m": 0.04, "nozzle_station_m": 2.78, "specific_impulse_m_s": 1982.828, "thrust_profile": {"relative_thrust": [0.0, 1.0, 1.0, 0.0], "time_fraction": [0.0, 0.026595744680851068, 0.946808510638298, 1.0]}}, "name": "my 122 mm rocket", "parts": [{"mass_kg": 3.0, "name": "nose_and_fuze", "role": "warhead", "solid": {"aft_inner_radius_m": 0.045, "aft_radius_m": 0.061, "front_inner_radius_m": 0.0, "front_radius_m": 0.008, "kind": "cone", "length_m": 0.25}, "station_m": 0.0}, {"mass_kg": 9.0, "name": "warhead_case", "role": "warhead", "solid": {"inner_radius_m": 0.042, "kind": "cylinder", "length_m": 0.45, "outer_radius_m": 0.061}, "station_m": 0.25}, {"mass_kg": 6.4, "name": "explosive", "role": "explosive", "solid": {"inner_radius_m": 0.0, "kind": "cylinder", "length_m": 0.43, "outer_radius_m": 0.042}, "station_m": 0.25}, {"mass_kg": 2.9, "name": "forward_closure_and_igniter", "role": "body", "solid": {"inner_radius_m": 0.0, "kind": "cylinder", "length_m": 0.06, "outer_radius_m": 0.059}, "station_m": 0.7}, {"mass_kg": 19.4, "name": "motor_case", "role": "body", "solid": {"aft_radius_m": 0.061, "front_radius_m": 0.061, "kind": "shell", "length_m": 1.9, "wall_thickness_m": 0.002}, "station_m": 0.7}, {"mass_kg": 3.4, "name": "nozzle", "role": "nozzle", "solid": {"aft_inner_radius_m": 0.04, "aft_radius_m": 0.045, "front_inner_radius_m": 0.02, "front_radius_m": 0.058, "kind": "cone", "length_m": 0.2}, "station_m": 2.6}, {"mass_kg": 1.7, "name": "tail_housing", "role": "body", "solid": {"aft_radius_m": 0.061, "front_radius_m": 0.061, "kind": "shell", "length_m": 0.27, "wall_thickness_m": 0.002}, "station_m": 2.6}, {"mass_kg": 0.3, "name": "fins", "role": "body", "solid": {"chord_m": 0.15, "count": 4, "kind": "fins", "root_radius_m": 0.061, "span_m": 0.08, "thickness_m": 0.003}, "station_m": 2.72}, {"mass_kg": 20.5, "name": "propellant_grain", "role": "propellant", "solid": {"inner_radius_m": 0.01, "kind": "cylinder", "length_m": 1.7, "outer_radius_m": 0.0485}, "station_m": 0.78}], "reference_diameter_m": 0.122}}
            schema:
              type: object
              required: [design]
              additionalProperties: false
              properties:
                design: { $ref: "#/components/schemas/RocketDesign" }
      responses:
        "201":
          description: Stored (or found stored before), with its mass properties.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Rocket" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/rockets/reference:
    get:
      operationId: getReferenceRocket
      tags: [rockets]
      summary: The built-in 122 mm reference rocket
      responses:
        "200":
          description: The reference design (id null) and its mass properties.
          content:
            application/json:
              example: {"design": {"aerodynamics": {"cl_delta_per_rad": [5.0, 5.0], "clp": [-9.0, -9.0], "cm_alpha_dot": [0.0, 0.0], "cm_alpha_per_rad": [-30.0, -30.0], "cmq": [-1100.0, -1100.0], "cn_alpha_per_rad": [6.0, 6.0], "cn_delta_warhead_per_rad": [2.0, 2.0], "drag_form_factor": 1.444077, "drag_law": {"cx": [0.157, 0.157], "mach": [0.0, 0.4], "name": "1943 law (cx43)"}, "fin_cant_deg": 1.0, "mach": [0.0, 0.8], "moment_reference_station_m": 1.34, "warhead_force_station_m": 0.17}, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "launcher": {"groove_lead_m": 16.56, "tube_travel_m": 3.0}, "length_m": 2.87, "motor": {"burn_time_s": 1.88, "nozzle_exit_radius_m": 0.04, "nozzle_station_m": 2.78, "specific_impulse_m_s": 1982.828, "thrust_profile": {"relative_thrust": [0.0, 1.0], "time_fraction": [0.0, 0.026595744680851068]}}, "name": "122 mm reference rocket (Trzun, Vrdoljak & Cajner)", "parts": [{"mass_kg": 3.0, "name": "nose_and_fuze", "role": "warhead", "solid": {"aft_inner_radius_m": 0.045, "aft_radius_m": 0.061, "front_inner_radius_m": 0.0, "front_radius_m": 0.008, "kind": "cone", "length_m": 0.25}, "station_m": 0.0}, {"mass_kg": 9.0, "name": "warhead_case", "role": "warhead", "solid": {"inner_radius_m": 0.042, "kind": "cylinder", "length_m": 0.45, "outer_radius_m": 0.061}, "station_m": 0.25}], "reference_diameter_m": 0.122}, "id": null, "mass_properties": {"cg_from_nose_m": 1.3496861750974813, "ix_kg_m2": 0.15016350555308505, "iy_kg_m2": 41.5378558806034, "iz_kg_m2": 41.5378558806034, "mass_kg": 66.6}, "name": "122 mm reference rocket (Trzun, Vrdoljak & Cajner)"}
              schema: { $ref: "#/components/schemas/ReferenceRocket" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /api/rockets/preview:
    post:
      operationId: previewRocket
      tags: [rockets]
      summary: Build a design without storing it (the editor's side view)
      description: >
        Makes every check a POST to /api/rockets makes (the design's rules, the parts' fit, the
        flyability checks) and answers what the flight would use: the mass and centre of gravity at
        launch and at burn-out, the centre of pressure and static margins on the coefficients' Mach
        grid, and the coefficient tables (the design's own, or those estimated from its geometry).
        Nothing is stored. A design that cannot be built is a 422 naming the field, as its POST
        would be.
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
        "200":
          description: The design as built.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/DesignPreview" }
              example: {"launch": {"mass_kg": 26.6, "cg_from_nose_m": 1.057386}, "burnout": {"mass_kg": 19.6, "cg_from_nose_m": 0.981452}, "mass_properties": {"mass_kg": 26.6, "cg_from_nose_m": 1.057386, "ix_kg_m2": 0.05008, "iy_kg_m2": 6.87104, "iz_kg_m2": 6.87104}, "centre_of_pressure": [{"mach": 0.0, "cn_alpha_per_rad": 11.782171, "cp_from_nose_m": 1.553904, "static_margin_launch_calibres": 4.96518, "static_margin_burnout_calibres": 5.724517}, {"mach": 0.8, "cn_alpha_per_rad": 12.590825, "cp_from_nose_m": 1.571682, "static_margin_launch_calibres": 5.142963, "static_margin_burnout_calibres": 5.9023}, {"mach": 1.3, "cn_alpha_per_rad": 16.023774, "cp_from_nose_m": 1.667811, "static_margin_launch_calibres": 6.104253, "static_margin_burnout_calibres": 6.863589}], "aerodynamics": {"drag_law": {"name": "1943 law (cx43)", "mach": [0.0, 0.4, 0.6], "cx": [0.157, 0.157, 0.158]}, "drag_form_factor": 1.4, "mach": [0.0, 0.8, 1.3], "cn_alpha_per_rad": [11.782171, 12.590825, 16.023774], "cm_alpha_per_rad": [-58.5006, -64.754149, -97.813167], "cmq": [-1655.33769, -1771.985357, -2494.414855], "cm_alpha_dot": [0.0, 0.0, 0.0], "clp": [-107.869289, -116.786419, -154.64201], "cl_delta_per_rad": [14.353702, 15.540266, 20.577547], "cn_delta_warhead_per_rad": [2.0, 2.0, 2.0], "moment_reference_station_m": 1.057386, "warhead_force_station_m": 0.2, "fin_cant_deg": 1.0}}
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/rockets/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getRocket
      tags: [rockets]
      summary: A stored rocket design
      responses:
        "200":
          description: The design and its mass properties.
          content:
            application/json:
              example: {"created_at": "2026-12-18T11:21:25.974Z", "design": {"aerodynamics": {"cl_delta_per_rad": [5.0, 5.0], "clp": [-9.0, -9.0], "cm_alpha_dot": [0.0, 0.0], "cm_alpha_per_rad": [-30.0, -30.0], "cmq": [-1100.0, -1100.0], "cn_alpha_per_rad": [6.0, 6.0], "cn_delta_warhead_per_rad": [2.0, 2.0], "drag_form_factor": 1.444077, "drag_law": {"cx": [0.157, 0.157], "mach": [0.0, 0.4], "name": "1943 law (cx43)"}, "fin_cant_deg": 1.0, "mach": [0.0, 0.8], "moment_reference_station_m": 1.34, "warhead_force_station_m": 0.17}, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "launcher": {"groove_lead_m": 16.56, "tube_travel_m": 3.0}, "length_m": 2.87, "motor": {"burn_time_s": 1.88, "nozzle_exit_radius_m": 0.04, "nozzle_station_m": 2.78, "specific_impulse_m_s": 1982.828, "thrust_profile": {"relative_thrust": [0.0, 1.0], "time_fraction": [0.0, 0.026595744680851068]}}, "name": "my 122 mm rocket", "parts": [{"mass_kg": 3.0, "name": "nose_and_fuze", "role": "warhead", "solid": {"aft_inner_radius_m": 0.045, "aft_radius_m": 0.061, "front_inner_radius_m": 0.0, "front_radius_m": 0.008, "kind": "cone", "length_m": 0.25}, "station_m": 0.0}, {"mass_kg": 9.0, "name": "warhead_case", "role": "warhead", "solid": {"inner_radius_m": 0.042, "kind": "cylinder", "length_m": 0.45, "outer_radius_m": 0.061}, "station_m": 0.25}], "reference_diameter_m": 0.122}, "id": 1, "mass_properties": {"cg_from_nose_m": 1.3496861750974813, "ix_kg_m2": 0.15016350555308505, "iy_kg_m2": 41.5378558806034, "iz_kg_m2": 41.5378558806034, "mass_kg": 66.6}, "name": "my 122 mm rocket"}
              schema: { $ref: "#/components/schemas/Rocket" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/imports/rocketpy:
    post:
      operationId: importRocketPy
      tags: [rockets]
      summary: A RocketPy-style rocket description made into a design
      description: >
        The JSON names RocketPy's own constructor arguments: `rocket` (radius, mass, inertia,
        center_of_mass_without_motor, coordinate_system_orientation, power_off_drag), `motor` (a
        solid motor's thrust_source as [[t, F], …], dry mass and inertia, grains, nozzle, its
        orientation), `motor_position`, `nose`, `fins` (trapezoidal) and `tails`. The answer is a
        design whose aerodynamics come from its geometry, built with every check a stored design
        gets, so it can be posted to /api/rockets as it is; it is not stored. Parachutes, rail
        buttons, air brakes, elliptical and free-form fins, power-series noses and non-solid motors
        cannot be mapped and are refused (422), each named. The mapping is in docs/design-format.md.
      requestBody:
        required: true
        content:
          application/json:
            schema: { type: object, required: [rocket, motor, motor_position, nose] }
            example: {"name": "Calisto-like rocket (RocketPy's example dimensions; the thrust points are made up)", "rocket": {"radius": 0.0635, "mass": 14.426, "inertia": [6.321, 6.321, 0.034], "center_of_mass_without_motor": 0.0, "coordinate_system_orientation": "tail_to_nose", "power_off_drag": [[0.0, 0.45], [0.5, 0.44], [0.9, 0.5], [1.2, 0.62], [2.0, 0.5]], "power_on_drag": 0.4}, "motor": {"kind": "solid", "thrust_source": [[0.0, 0.0], [0.05, 1800.0], [0.2, 2000.0], [1.0, 1900.0], [2.0, 1700.0], [3.0, 1400.0], [3.6, 600.0], [3.9, 0.0]], "burn_time": 3.9, "dry_mass": 1.815, "dry_inertia": [0.125, 0.125, 0.002], "nozzle_radius": 0.033, "grain_number": 5, "grain_separation": 0.005, "grain_density": 1815, "grain_outer_radius": 0.033, "grain_initial_inner_radius": 0.015, "grain_initial_height": 0.12, "grains_center_of_mass_position": 0.397, "center_of_dry_mass_position": 0.317, "nozzle_position": 0.0, "throat_radius": 0.011, "coordinate_system_orientation": "nozzle_to_combustion_chamber"}, "motor_position": -1.255, "nose": {"length": 0.55829, "kind": "von karman", "position": 1.278}, "fins": [{"n": 4, "root_chord": 0.12, "tip_chord": 0.06, "span": 0.11, "position": -1.04956, "cant_angle": 0.5}], "tails": [{"top_radius": 0.0635, "bottom_radius": 0.0435, "length": 0.06, "position": -1.194656}], "rail_length": 5.2}
      responses:
        "200":
          description: The design, and what the import could not match exactly.
          content:
            application/json:
              schema:
                type: object
                required: [design, roll_inertia_given_kg_m2, roll_inertia_modelled_kg_m2, thrust, ignored]
                properties:
                  design: { $ref: "#/components/schemas/RocketDesign" }
                  roll_inertia_given_kg_m2: { type: number }
                  roll_inertia_modelled_kg_m2: { type: number, description: "The dry rocket's roll inertia as its two cylinders have it." }
                  thrust: { type: object }
                  ignored: { type: array, items: { type: string }, description: "Fields read but not used by the model." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/imports/thrust-curve:
    post:
      operationId: importThrustCurve
      tags: [imports]
      summary: Read a static-firing thrust curve (RASP .eng or CSV) and, with a stored design, the motor it makes
      description: >
        The file is the body, as text (`Content-Type: text/plain` or `text/csv`), in the format the
        query names. A RASP `.eng` file: `;` comment lines, one header line `name diameter_mm
        length_mm delays propellant_mass_kg total_mass_kg manufacturer`, then one `time_s thrust_n`
        pair a line, the times increasing and the last point at zero thrust. A CSV: two
        comma-separated columns, time in s and thrust in N, with an optional header row; it need not
        end at zero thrust. In both, a first point after 0 s gets the ignition point (0 s, 0 N) put
        before it, as RocketPy and OpenRocket do (`leading_zero_added`). The answer sums the curve:
        the burn time is the last point's time, the total impulse the trapezoid rule over the points
        (the rocket's own curve is piecewise linear between them), and `profile` is the curve as a
        design's `motor.thrust_profile` (time / burn time against thrust / max thrust). With
        `rocket_id`, the stored design's motor with the curve put in (its specific impulse the
        file's impulse over the design's propellant mass), to paste into the design, and the
        propellant masses compared: a `.eng` file whose propellant mass is more than 2 % off the
        design's propellant parts' is refused (422, `propellant_mass_kg`), since its impulse belongs
        to its own grain. A file that breaks a rule is refused with 422 naming its line and column
        (`line 7, time_s`) and the rule. Nothing is stored.
      parameters:
        - { name: format, in: query, required: true, schema: { type: string, enum: [eng, csv] }, description: "The body's format: eng (RASP) or csv (time_s,thrust_n). Missing or other: 422, field format." }
        - { name: rocket_id, in: query, required: false, schema: { type: integer, format: int64 }, example: 1, description: "A stored design to check the curve against and apply it to (one that names no stored design: 422, field rocket_id)." }
        - { name: name, in: query, required: false, schema: { type: string, minLength: 1, pattern: "\\S" }, description: "The curve's name, for a CSV (\"thrust curve\" without it); a .eng file names its motor in its header, so with format=eng this is refused (422, field name)." }
      requestBody:
        required: true
        content:
          text/plain:
            schema: { type: string, description: "The file's text, UTF-8." }
            example: "; a made-up motor\nTP122 122 1700 0 20.5 46.2 tolplan\n0.055 26000\n1.700 19800\n1.900 0\n"
          text/csv:
            schema: { type: string, description: "time_s,thrust_n rows, with an optional header row." }
            example: "time_s,thrust_n\n0.055,26000\n1.700,19800\n1.900,0\n"
      responses:
        "200":
          description: The curve, summed, and with a rocket_id the motor it makes in that design.
          content:
            application/json:
              example: {"name": "TP122", "burn_time_s": 1.9, "total_impulse_n_s": 40684.00000000001, "propellant_mass_kg": 20.5, "average_thrust_n": 21412.631578947374, "max_thrust_n": 26000.0, "profile": {"time_fraction": [0.0, 0.005263157894736843, 0.013157894736842106, 0.02105263157894737, 0.02894736842105263, 0.04210526315789474, 0.06315789473684211, 0.10526315789473685, 0.15789473684210525, 0.2105263157894737, 0.2631578947368421, 0.3157894736842105, 0.3684210526315789, 0.4210526315789474, 0.4736842105263158, 0.5263157894736842, 0.5789473684210527, 0.631578947368421, 0.6842105263157895, 0.7368421052631579, 0.7894736842105263, 0.8421052631578948, 0.8947368421052632, 0.9263157894736842, 0.9526315789473685, 0.9789473684210527, 1.0], "relative_thrust": [0.0, 0.16153846153846155, 0.6076923076923076, 0.9346153846153846, 1.0, 0.9769230769230769, 0.9423076923076923, 0.9153846153846154, 0.8961538461538462, 0.8884615384615384, 0.8846153846153846, 0.8846153846153846, 0.8884615384615384, 0.8923076923076924, 0.8961538461538462, 0.8961538461538462, 0.8923076923076924, 0.8846153846153846, 0.8730769230769231, 0.8576923076923076, 0.8384615384615385, 0.8115384615384615, 0.7615384615384615, 0.6269230769230769, 0.3769230769230769, 0.13846153846153847, 0.0]}, "points": 26, "leading_zero_added": true, "rocket": {"rocket_id": 1, "motor": {"burn_time_s": 1.9, "specific_impulse_m_s": 1984.585365853659, "nozzle_station_m": 2.78, "nozzle_exit_radius_m": 0.04, "thrust_profile": {"time_fraction": [0.0, 0.005263157894736843, 0.013157894736842106, 0.02105263157894737, 0.02894736842105263, 0.04210526315789474, 0.06315789473684211, 0.10526315789473685, 0.15789473684210525, 0.2105263157894737, 0.2631578947368421, 0.3157894736842105, 0.3684210526315789, 0.4210526315789474, 0.4736842105263158, 0.5263157894736842, 0.5789473684210527, 0.631578947368421, 0.6842105263157895, 0.7368421052631579, 0.7894736842105263, 0.8421052631578948, 0.8947368421052632, 0.9263157894736842, 0.9526315789473685, 0.9789473684210527, 1.0], "relative_thrust": [0.0, 0.16153846153846155, 0.6076923076923076, 0.9346153846153846, 1.0, 0.9769230769230769, 0.9423076923076923, 0.9153846153846154, 0.8961538461538462, 0.8884615384615384, 0.8846153846153846, 0.8846153846153846, 0.8884615384615384, 0.8923076923076924, 0.8961538461538462, 0.8961538461538462, 0.8923076923076924, 0.8846153846153846, 0.8730769230769231, 0.8576923076923076, 0.8384615384615385, 0.8115384615384615, 0.7615384615384615, 0.6269230769230769, 0.3769230769230769, 0.13846153846153847, 0.0]}}, "propellant": {"file_kg": 20.5, "design_kg": 20.5, "difference_percent": 0.0, "max_difference_percent": 2.0}}}
              schema: { $ref: "#/components/schemas/ThrustImport" }
        "400":
          description: "The request cannot be read: a body that is not text/plain or text/csv (field Content-Type) or not UTF-8, or a query parameter that is not one of these or not of its type."
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422":
          description: "The file breaks a rule of its format (field `line 7, time_s`, `line 1, propellant_mass_kg`, `line 4`), the query does (format, name, rocket_id), or the curve does not fit the rocket (propellant_mass_kg, or the design's own field when the rocket cannot fly with the motor)."
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /api/rockets/{id}/calibrations:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      operationId: createCalibration
      tags: [rockets]
      summary: Fit a stored design's drag form factor and specific impulse to your firing table, and store the calibrated design
      description: >
        Each point of the table (an elevation with its range, and where measured its time of flight
        and its speed at the end of the burn) is flown by the design's ideal rocket in the
        calibration's scenario (45° N, firing north, sea level, no wind, rotating Earth). The drag
        form factor (aerodynamics.drag_form_factor) and the effective specific impulse
        (motor.specific_impulse_m_s) are fitted by least squares over every observation, each
        residual relative to its observed value (Levenberg–Marquardt, finite-difference Jacobians),
        with each value's 95 % interval (s²·(JᵀJ)⁻¹ on n − 2 degrees of freedom, Student's t; none
        when n = 2) and each point's residual. The spin is not fitted: a firing table carries no
        information on it. The calibrated design is stored as a rocket of its own, named
        "<name> (calibrated)" (the same design stored before is found, as POST /api/rockets does);
        `Location` is that rocket. The table is checked first (422 with the row and column, nothing
        stored): elevations within 0.5–85° (inside (0, 90), the launcher's limits), ranges, times and
        speeds finite and > 0, at least 2 observations and 2 distinct elevations (one elevation cannot
        separate the drag from the impulse), ranges that rise with the elevation below 45°, at most
        100 points; then an observation more than 10 times off what the design flies there (other
        units, another rocket). A fit that does not converge, or that leaves the sane range (form
        factor 0.2–5, specific impulse within ±50 % of the design's), is refused with 422 and nothing
        stored.
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/FiringTableRequest" }
            example: {"points": [{"elevation_deg": 10, "range_m": 8314, "time_of_flight_s": 18.1}, {"elevation_deg": 20, "range_m": 13210, "time_of_flight_s": 34.8}, {"elevation_deg": 30, "range_m": 16363, "time_of_flight_s": 49.3}, {"elevation_deg": 40, "range_m": 18318}, {"elevation_deg": 50, "range_m": 18722, "time_of_flight_s": 74.6}]}
          text/csv:
            schema: { $ref: "#/components/schemas/FiringTableCsv" }
            example: "elevation_deg,range_m,time_of_flight_s\n10,8314,18.1\n20,13210,34.8\n30,16363,49.3\n40,18318,\n50,18722,74.6\n"
      responses:
        "201":
          description: Fitted; the calibrated design stored (or found stored), with the fit.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              example: {"rocket_id": 2, "name": "my 122 mm rocket (calibrated)", "from_rocket_id": 1, "fit": {"parameters": [{"name": "aerodynamics.drag_form_factor", "start": 1.444077, "value": 1.5783158736216312, "standard_error": 0.015642601691209027, "interval_95": [1.541326998304592, 1.6153047489386703], "sane_range": [0.2, 5.0]}, {"name": "motor.specific_impulse_m_s", "start": 1982.828, "value": 1918.642109392834, "standard_error": 6.750853488142252, "interval_95": [1902.6788775158232, 1934.605341269845], "sane_range": [991.414, 2974.242]}], "correlation": 0.9467061364437458, "observations": 9, "degrees_of_freedom": 7, "points": [{"row": "points[0]", "elevation_deg": 10.0, "range_m": {"observed": 8314.0, "fitted": 8350.714932357314, "difference": -36.714932357313955}, "time_of_flight_s": {"observed": 18.1, "fitted": 17.991870917117573, "difference": 0.10812908288242795}}, {"row": "points[1]", "elevation_deg": 20.0, "range_m": {"observed": 13210.0, "fitted": 13219.273363986218, "difference": -9.2733639862181}, "time_of_flight_s": {"observed": 34.8, "fitted": 34.8713662072984, "difference": -0.0713662072984036}}, {"row": "points[2]", "elevation_deg": 30.0, "range_m": {"observed": 16363.0, "fitted": 16344.582158553952, "difference": 18.417841446047532}, "time_of_flight_s": {"observed": 49.3, "fitted": 49.18596314434492, "difference": 0.1140368556550797}}, {"row": "points[3]", "elevation_deg": 40.0, "range_m": {"observed": 18318.0, "fitted": 18263.744612905262, "difference": 54.25538709473767}}, {"row": "points[4]", "elevation_deg": 50.0, "range_m": {"observed": 18722.0, "fitted": 18716.121202725182, "difference": 5.878797274817771}, "time_of_flight_s": {"observed": 74.6, "fitted": 74.88802275435019, "difference": -0.28802275435019453}}], "rms": {"relative": 0.0031672530235029857, "range_m": 30.826630394361963, "time_of_flight_s": 0.16788876196780092}, "iterations": 5, "flights": 75, "converged": true, "spin": "not fitted: a firing table of ranges, times and burn-out speeds carries no information on the spin (doubling the reference rocket's groove lead or its fin cant moves its ideal range by under 1 cm at 10–50°: the spin spreads the rounds, it does not lengthen them); the design's groove lead and fin cant are kept. The reference's groove lead is fitted to the paper's dispersion instead (tolplan calibrate --spin)."}}
              schema: { $ref: "#/components/schemas/Calibration" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "404": { $ref: "#/components/responses/NotFound" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/InvalidFiringTable" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /api/cost-tables:
    get:
      operationId: listCostTables
      tags: [cost tables]
      summary: The cost tables at their latest versions, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorCostTables"
      responses:
        "200":
          description: The tables.
          content:
            application/json:
              example: {"cost_tables": [{"created_at": "2026-12-18T11:21:25.982Z", "id": 1, "name": "plant A", "table": {"currency": "EUR", "steps": [{"levels": [{"cost": 12.0, "cp": 0.8335, "level": "LQ"}, {"cost": 18.0, "cp": 1.165, "level": "SQ"}, {"cost": 30.0, "cp": 1.835, "level": "HQ"}], "step": "warhead"}, {"levels": [{"cost": 8.0, "cp": 0.8335, "level": "LQ"}, {"cost": 14.0, "cp": 1.165, "level": "SQ"}, {"cost": 26.0, "cp": 1.835, "level": "HQ"}], "step": "warhead_chamber"}, {"levels": [{"cost": 20.0, "cp": 0.8335, "level": "LQ"}, {"cost": 32.0, "cp": 1.165, "level": "SQ"}, {"cost": 55.0, "cp": 1.835, "level": "HQ"}], "step": "propellant"}]}, "version": 2}], "next": null}
              schema:
                type: object
                required: [cost_tables, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
                  cost_tables:
                    type: array
                    items: { $ref: "#/components/schemas/CostTableVersion" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createCostTable
      tags: [cost tables]
      summary: Create a cost table (version 1)
      requestBody:
        required: true
        content:
          application/json:
            example: {"name": "plant A", "table": {"currency": "EUR", "steps": [{"step": "warhead", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 12.0}, {"level": "SQ", "cp": 1.165, "cost": 18.0}, {"level": "HQ", "cp": 1.835, "cost": 30.0}]}, {"step": "warhead_chamber", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 8.0}, {"level": "SQ", "cp": 1.165, "cost": 14.0}, {"level": "HQ", "cp": 1.835, "cost": 26.0}]}, {"step": "propellant", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 20.0}, {"level": "SQ", "cp": 1.165, "cost": 32.0}, {"level": "HQ", "cp": 1.835, "cost": 55.0}]}, {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}, {"level": "SQ", "cp": 1.165, "cost": 95.0}, {"level": "HQ", "cp": 1.835, "cost": 260.0}]}]}}
            schema:
              type: object
              required: [name, table]
              additionalProperties: false
              properties:
                name: { type: string, minLength: 1, pattern: "\\S", description: "Not blank." }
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
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/CostTableVersion" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/cost-tables/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getCostTable
      tags: [cost tables]
      summary: A cost table at its latest version
      responses:
        "200":
          description: "The latest version; as CSV (the table alone, currency on every row) for Accept: text/csv."
          headers:
            ETag: { $ref: "#/components/headers/VersionTag" }
          content:
            application/json:
              example: {"created_at": "2026-12-18T11:21:25.979Z", "id": 1, "name": "plant A", "table": {"currency": "EUR", "steps": [{"levels": [{"cost": 12.0, "cp": 0.8335, "level": "LQ"}, {"cost": 18.0, "cp": 1.165, "level": "SQ"}, {"cost": 30.0, "cp": 1.835, "level": "HQ"}], "step": "warhead"}, {"levels": [{"cost": 8.0, "cp": 0.8335, "level": "LQ"}, {"cost": 14.0, "cp": 1.165, "level": "SQ"}, {"cost": 26.0, "cp": 1.835, "level": "HQ"}], "step": "warhead_chamber"}, {"levels": [{"cost": 20.0, "cp": 0.8335, "level": "LQ"}, {"cost": 32.0, "cp": 1.165, "level": "SQ"}, {"cost": 55.0, "cp": 1.835, "level": "HQ"}], "step": "propellant"}]}, "version": 1}
              schema: { $ref: "#/components/schemas/CostTableVersion" }
            text/csv:
              schema: { type: string }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
    put:
      operationId: updateCostTable
      tags: [cost tables]
      summary: Update a cost table; the update is a new version and the old ones are kept
      requestBody:
        required: true
        content:
          application/json:
            example: {"table": {"currency": "EUR", "steps": [{"step": "warhead", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 12.0}, {"level": "SQ", "cp": 1.165, "cost": 18.0}, {"level": "HQ", "cp": 1.835, "cost": 30.0}]}, {"step": "warhead_chamber", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 8.0}, {"level": "SQ", "cp": 1.165, "cost": 14.0}, {"level": "HQ", "cp": 1.835, "cost": 26.0}]}, {"step": "propellant", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 20.0}, {"level": "SQ", "cp": 1.165, "cost": 32.0}, {"level": "HQ", "cp": 1.835, "cost": 55.0}]}, {"step": "nozzle", "levels": [{"level": "LQ", "cp": 0.8335, "cost": 40.0}, {"level": "SQ", "cp": 1.165, "cost": 105.0}, {"level": "HQ", "cp": 1.835, "cost": 260.0}]}]}}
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
        - { name: If-Match, in: header, required: false, schema: { type: string }, description: "The ETag of the version the change was made to (\"v3\"); a stale one answers 412." }
      description: >
        The new version is committed together with every optimisation goal on the table's duty to be
        solved again, and the answer comes at once: the server's duty pass solves those goals after
        it (within seconds; see a goal's history). To wait for a goal's new answer, poll
        `GET /api/optimisations/{id}` until `solution.cost_table_version` is this version, as the
        page does. The same table as the latest version writes nothing and solves nothing
        (goals_to_solve is empty).
      responses:
        "200":
          description: The new version (or the latest, unchanged), and the goals to be solved again on it.
          headers:
            ETag: { $ref: "#/components/headers/VersionTag" }
          content:
            application/json:
              schema:
                allOf:
                  - { $ref: "#/components/schemas/CostTableVersion" }
                  - type: object
                    required: [goals_to_solve]
                    properties:
                      goals_to_solve:
                        type: array
                        description: The ids of the goals the duty pass solves again on this version.
                        items: { type: integer, format: int64 }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "412":
          description: If-Match names a version that is no longer the latest; nothing was written.
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/cost-tables/{id}/versions:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: listCostTableVersions
      tags: [cost tables]
      summary: Every version of a cost table, oldest first
      responses:
        "200":
          description: The versions.
          content:
            application/json:
              example: {"versions": [{"created_at": "2026-12-18T11:21:25.979Z", "id": 1, "name": "plant A", "table": {"currency": "EUR", "steps": [{"levels": [{"cost": 12.0, "cp": 0.8335, "level": "LQ"}, {"cost": 18.0, "cp": 1.165, "level": "SQ"}, {"cost": 30.0, "cp": 1.835, "level": "HQ"}], "step": "warhead"}, {"levels": [{"cost": 8.0, "cp": 0.8335, "level": "LQ"}, {"cost": 14.0, "cp": 1.165, "level": "SQ"}, {"cost": 26.0, "cp": 1.835, "level": "HQ"}], "step": "warhead_chamber"}, {"levels": [{"cost": 20.0, "cp": 0.8335, "level": "LQ"}, {"cost": 32.0, "cp": 1.165, "level": "SQ"}, {"cost": 55.0, "cp": 1.835, "level": "HQ"}], "step": "propellant"}]}, "version": 1}, {"created_at": "2026-12-18T11:21:25.982Z", "id": 1, "name": "plant A", "table": {"currency": "EUR", "steps": [{"levels": [{"cost": 12.0, "cp": 0.8335, "level": "LQ"}, {"cost": 18.0, "cp": 1.165, "level": "SQ"}, {"cost": 30.0, "cp": 1.835, "level": "HQ"}], "step": "warhead"}, {"levels": [{"cost": 8.0, "cp": 0.8335, "level": "LQ"}, {"cost": 14.0, "cp": 1.165, "level": "SQ"}, {"cost": 26.0, "cp": 1.835, "level": "HQ"}], "step": "warhead_chamber"}, {"levels": [{"cost": 20.0, "cp": 0.8335, "level": "LQ"}, {"cost": 32.0, "cp": 1.165, "level": "SQ"}, {"cost": 55.0, "cp": 1.835, "level": "HQ"}], "step": "propellant"}]}, "version": 2}]}
              schema:
                type: object
                required: [versions]
                properties:
                  versions:
                    type: array
                    items: { $ref: "#/components/schemas/CostTableVersion" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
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
      operationId: getTradeoff
      tags: [optimisations]
      summary: The trade-off curve of a cost table on a surface
      description: Every non-dominated mix (none is as cheap and smaller), by increasing cost and decreasing area.
      responses:
        "200":
          description: The curve (`points` is null past 2^20 mixes).
          content:
            application/json:
              example: {"area_kind": "paper", "cost_table_id": 1, "cost_table_version": 2, "currency": "EUR", "points": [{"area_m2": 104338.60803476526, "cost": 80.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 0.8335}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "LQ"}}, {"area_m2": 100439.66702812248, "cost": 86.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 1.165}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}}, {"area_m2": 99728.2337527453, "cost": 92.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 1.165, "warhead_chamber": 1.165}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "SQ", "warhead_chamber": "SQ"}}], "surface_id": 1}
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
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The surface is still being computed.
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/measurement-sets:
    get:
      operationId: listMeasurementSets
      tags: [measurement sets]
      summary: The measurement sets at their latest versions, without their data, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorMeasurementSets"
      responses:
        "200":
          description: The sets, each with the number of parts measured per characteristic (read one for its data and its capability report).
          content:
            application/json:
              example: {"measurement_sets": [{"id": 1, "name": "lot 14", "rocket_id": 1, "version": 1, "created_at": "2026-12-25T03:31:15.621Z", "parts": {"fin_alignment": 50, "fin_cant": 50, "impulse": 50, "nozzle": 50, "propellant": 50, "warhead": 50, "warhead_chamber": 50, "warhead_mass": 50}}, {"id": 2, "name": "nozzle and warhead, signed", "rocket_id": 1, "version": 3, "created_at": "2026-12-25T03:31:34.023Z", "parts": {"nozzle": 3}}], "next": "measurement_sets.2"}
              schema:
                type: object
                required: [measurement_sets, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
                  measurement_sets:
                    type: array
                    items: { $ref: "#/components/schemas/MeasurementSetSummary" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createMeasurementSet
      tags: [measurement sets]
      summary: Store a set of measured parts for a stored design (version 1), with its capability report
      description: >
        The parts as measured, one series per characteristic of the design (not every characteristic
        need be measured), as JSON (`{"name", "rocket_id", "measurements"}`) or as a CSV file
        (`Content-Type: text/csv`, with `?name=…&rocket_id=…`). The whole set is checked against the
        design before anything is stored: every name a characteristic of it, a magnitude or two
        components only for a tilt or an offset, at least two values that are not all equal, a
        subgroup label and a time for every value of a series or for none, no subgroup of one value
        among larger ones, finite numbers (magnitudes ≥ 0), units (in a CSV) the characteristic's.
        The first value that breaks a rule is refused with 422 naming its place: `row 3, value`
        (the file's line, the header being row 1, and the column) for a CSV, the JSON path
        (`measurements.nozzle[1]`) for JSON. A mix (`{"measured": id}`) or a goal (`measured`) may
        then take a characteristic's quality from the set.
      parameters:
        - { name: name, in: query, required: false, schema: { type: string }, example: "lot 14", description: "The set's name, for a CSV body (required with one; not blank)." }
        - { name: rocket_id, in: query, required: false, schema: { type: integer, format: int64 }, example: 1, description: "The stored design the parts are of, for a CSV body (required with one)." }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/MeasurementSetRequest" }
            examples:
              signed:
                summary: Signed values (δ in the plane of the largest reading) of two characteristics, as plain arrays.
                value: {"name": "nozzle and warhead, signed", "rocket_id": 1, "measurements": {"nozzle": [0.012, -0.031, 0.004, 0.027, -0.018, 0.009, -0.022, 0.015, 0.001, -0.007], "warhead": [0.05, -0.12, 0.08, 0.02, -0.04, 0.11, -0.09, 0.03]}}
              magnitudes_and_components:
                summary: A runout (magnitudes, with times), a tilt read in two perpendicular planes (components, in subgroups of 3), and signed values in subgroups labelled by strings.
                value: {"name": "runout and two-plane gauge, in subgroups", "rocket_id": 1, "measurements": {"nozzle": {"magnitudes": [0.021, 0.034, 0.012, 0.045, 0.028, 0.017, 0.039, 0.025], "times": ["2026-03-02T08:00", "2026-03-02T08:10", "2026-03-02T08:20", "2026-03-02T08:30", "2026-03-02T08:40", "2026-03-02T08:50", "2026-03-02T09:00", "2026-03-02T09:10"]}, "propellant": {"components": [[0.05, -0.03], [0.02, 0.04], [-0.06, 0.01], [0.03, 0.02], [-0.01, -0.05], [0.04, 0.03], [0.07, -0.02], [-0.02, 0.06], [0.01, 0.03]], "subgroups": [1, 1, 1, 2, 2, 2, 3, 3, 3]}, "fin_cant": {"values": [0.02, -0.03, 0.01, 0.04, -0.02, 0.0], "subgroups": ["A", "A", "B", "B", "C", "C"]}}}
          text/csv:
            schema: { $ref: "#/components/schemas/MeasurementCsv" }
            examples:
              wide:
                summary: "The wide layout (static/examples/eight-characteristics-measurements.csv, cut short): a part column, one column per characteristic with its unit; POST it with ?name=lot%2014&rocket_id=1."
                value: "part,warhead [deg],warhead_chamber [deg],propellant [deg],nozzle [deg],fin_cant [deg],fin_alignment [deg],warhead_mass [kg],impulse [percent]\n1,0.00688629,0.0152801,-0.100746,-0.0226474,0.0110243,-0.0147351,-0.105741,0.568797\n2,-0.0850175,0.0567477,-0.268448,0.00503921,0.014534,0.0676385,0.117489,-0.815071\n3,-0.135351,0.136041,-0.0863301,-0.0277496,0.00844197,0.0129351,-0.106965,0.207628\n4,0.317044,0.0357782,-0.195209,0.0103401,0.0402662,0.0349191,-0.0161492,-0.13359\n"
              long:
                summary: "The long layout: one row per value; nozzle:magnitude a runout, propellant:x with propellant:y the two components of each part."
                value: "characteristic,value,subgroup,unit\nnozzle:magnitude,0.021,,deg\nnozzle:magnitude,0.034,,deg\nnozzle:magnitude,0.012,,deg\npropellant:x,0.05,1,deg\npropellant:x,0.02,1,deg\npropellant:x,-0.06,2,deg\npropellant:x,0.03,2,deg\npropellant:y,-0.03,1,deg\npropellant:y,0.04,1,deg\npropellant:y,0.01,2,deg\npropellant:y,0.02,2,deg\n"
      responses:
        "201":
          description: Stored as version 1, with the report of every characteristic it measures.
          headers:
            Location: { $ref: "#/components/headers/Location" }
            ETag: { $ref: "#/components/headers/SetVersionTag" }
          content:
            application/json:
              example: {"id": 3, "name": "runout and two-plane gauge, in subgroups", "rocket_id": 1, "version": 1, "created_at": "2026-12-25T03:31:23.794Z", "measurements": {"propellant": {"form": "components", "values": [0.05, 0.02, -0.06, 0.03, -0.01, 0.04], "y": [-0.03, 0.04, 0.01, 0.02, -0.05, 0.03], "subgroups": ["1", "1", "1", "2", "2", "2"]}, "nozzle": {"form": "magnitude", "values": [0.021, 0.034, 0.012, 0.045, 0.028, 0.017], "times": ["2026-03-02T08:00", "2026-03-02T08:10", "2026-03-02T08:20", "2026-03-02T08:30", "2026-03-02T08:40", "2026-03-02T08:50"]}}, "capability": {"confidence": 0.95, "characteristics": [{"characteristic": "propellant", "label": "Propellant grain in the chamber (δ_P)", "unit": "deg", "form": "components", "lsl": null, "usl": 0.33, "figures": {"n": 9, "mean": 0.05206373782109503, "sigma_within": 0.05354126134736337, "within_method": "half_normal", "within_df": 9.0, "sigma_overall": 0.05354126134736337, "overall_df": 9.0, "confidence": 0.95, "cp": null, "cpk": {"value": 2.0544902610034783, "interval": {"low": 1.1253718239936759, "high": 2.9868931407478656}}, "cpu": {"value": 2.0544902610034783, "interval": {"low": 1.1253718239936759, "high": 2.9868931407478656}}, "cpl": null, "pp": null, "ppk": {"value": 2.0544902610034783, "interval": {"low": 1.1253718239936759, "high": 2.9868931407478656}}, "ppm_within": {"value": 0.0007116751475724949, "interval": {"low": 3.22683924768884e-13, "high": 735.1705729994522}}, "ppm_overall": {"value": 0.0007116751475724949, "interval": {"low": 3.22683924768884e-13, "high": 735.1705729994522}}}, "normality": {"a2": 2.3618328808756974, "a2_adjusted": 2.3618328808756974, "p_value": 0.008991008991008992}, "charts": [{"name": "Xbar", "points": [{"index": 0, "value": 0.05461950126714367, "lcl": 0.026334221103566136, "center": 0.05206373782109504, "ucl": 0.07779325453862394}, {"index": 1, "value": 0.04568190263018925, "lcl": 0.026334221103566136, "center": 0.05206373782109504, "ucl": 0.07779325453862394}], "violations": []}, {"name": "S", "points": [{"index": 0, "value": 0.008664013042045664, "lcl": null, "center": 0.013164850819801528, "ucl": 0.03380956969858835}, {"index": 1, "value": 0.008351386599174008, "lcl": null, "center": 0.013164850819801528, "ucl": 0.03380956969858835}], "violations": []}], "checks": [{"kind": "normality", "verdict": "fail", "sentence": "The values do not follow a half-normal distribution (Anderson–Darling A² = 2.36, p = 0.009): the expected ppm and the indices' meaning rest on that distribution and may be far off in the tails."}, {"kind": "stability", "verdict": "pass", "sentence": "The process was stable: on the X̄ and S charts of 3 subgroups, no point is beyond the control limits (rule 1), in a run of 9 on one side (rule 2) or in a trend of 6 (rule 3)."}, {"kind": "data", "verdict": "fail", "sentence": "With 9 parts, Cpk = 2.05 is known to ±0.93 (95 % interval 1.13 to 2.99, ±45 %): too few parts for a firm figure; about 36 parts would halve its width."}], "trusted_for": "The figures predict what the process will make; the indices still compare the spread with the tolerance, but the ppm rest on a distribution that does not fit and may be far off; with this little data only the lower end of the Cpk interval is a safe figure.", "values": [0.05830951894845301, 0.044721359549995794, 0.0608276253029822, 0.03605551275463989], "model": {"sigma": 0.05354126134736337, "mean": 0.0, "cp": 2.0544902610034783, "n": 9, "sigma_df": 9.0, "mean_se": 0.0}}, {"characteristic": "nozzle", "label": "Nozzle: thrust axis (δ_N)", "unit": "deg", "form": "magnitude", "lsl": null, "usl": 0.1146, "figures": {"n": 8, "mean": 0.027625000000000004, "sigma_within": 0.02954868863418477, "within_method": "half_normal", "within_df": 8.0, "sigma_overall": 0.02954868863418477, "overall_df": 8.0, "confidence": 0.95, "cp": null, "cpk": {"value": 1.2927815671591787, "interval": {"low": 0.6748101136046984, "high": 1.9139360482125116}}, "cpu": {"value": 1.2927815671591787, "interval": {"low": 0.6748101136046984, "high": 1.9139360482125116}}, "cpl": null, "pp": null, "ppk": {"value": 1.2927815671591787, "interval": {"low": 0.6748101136046984, "high": 1.9139360482125116}}, "ppm_within": {"value": 105.16963002062245, "interval": {"low": 0.009367091512898836, "high": 42925.89257473165}}, "ppm_overall": {"value": 105.16963002062245, "interval": {"low": 0.009367091512898836, "high": 42925.89257473165}}}, "normality": {"a2": 1.1473196506899317, "a2_adjusted": 1.1473196506899317, "p_value": 0.09090909090909091}, "charts": [{"name": "I", "points": [{"index": 0, "value": 0.021, "lcl": -0.022510123211327452, "center": 0.027625, "ucl": 0.07776012321132746}, {"index": 1, "value": 0.034, "lcl": -0.022510123211327452, "center": 0.027625, "ucl": 0.07776012321132746}], "violations": []}, {"name": "MR", "points": [{"index": 1, "value": 0.013000000000000001, "lcl": null, "center": 0.018857142857142857, "ucl": 0.061597459049442194}, {"index": 2, "value": 0.022000000000000002, "lcl": null, "center": 0.018857142857142857, "ucl": 0.061597459049442194}], "violations": []}], "checks": [{"kind": "normality", "verdict": "pass", "sentence": "The values are consistent with a half-normal distribution (Anderson–Darling A² = 1.15, p = 0.091)."}, {"kind": "stability", "verdict": "pass", "sentence": "The process was stable: on the I and MR charts of 8 parts, no point is beyond the control limits (rule 1), in a run of 9 on one side (rule 2) or in a trend of 6 (rule 3)."}, {"kind": "data", "verdict": "fail", "sentence": "With 8 parts, Cpk = 1.29 is known to ±0.62 (95 % interval 0.67 to 1.91, ±48 %): too few parts for a firm figure; about 32 parts would halve its width."}], "trusted_for": "The figures predict what the process will make; with this little data only the lower end of the Cpk interval is a safe figure.", "values": [0.021, 0.034, 0.012, 0.045], "model": {"sigma": 0.02954868863418477, "mean": 0.0, "cp": 1.2927815671591787, "n": 8, "sigma_df": 8.0, "mean_se": 0.0}}]}}
              schema: { $ref: "#/components/schemas/MeasurementSet" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/InvalidMeasurements" }
  /api/measurement-sets/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getMeasurementSet
      tags: [measurement sets]
      summary: A measurement set at its latest version (or another), with its capability report
      parameters:
        - { name: version, in: query, required: false, schema: { type: integer, format: int64, minimum: 1 }, description: "An older version (404 when the set has no such version); the latest when absent." }
      responses:
        "200":
          description: >
            The version's data as stored and its capability report; as CSV (the long layout,
            characteristic,value[,subgroup][,time],unit, which posted again gives the same set) for
            Accept: text/csv, with Content-Disposition naming the file.
          headers:
            ETag: { $ref: "#/components/headers/SetVersionTag" }
          content:
            application/json:
              example: {"id": 1, "name": "lot 14", "rocket_id": 1, "version": 1, "created_at": "2026-12-25T03:31:15.621Z", "measurements": {"nozzle": {"form": "signed", "values": [-0.0226474, 0.00503921, -0.0277496, 0.0103401]}}, "capability": {"confidence": 0.95, "characteristics": [{"characteristic": "nozzle", "label": "Nozzle: thrust axis (δ_N)", "unit": "deg", "form": "signed", "lsl": -0.1146, "usl": 0.1146, "figures": {"n": 50, "mean": 0.0021872618399999995, "sigma_within": 0.035806265860950294, "within_method": "moving_range", "within_df": 29.833350725185205, "sigma_overall": 0.03481422829120222, "overall_df": 49.0, "confidence": 0.95, "cp": {"value": 1.0668523813219035, "interval": {"low": 0.8041084113028661, "high": 1.3470261001530701}}, "cpk": {"value": 1.0464903786816022, "interval": {"low": 0.7653427944085365, "high": 1.327637962954668}}, "cpu": {"value": 1.0464903786816022, "interval": {"low": 0.7653427944085365, "high": 1.327637962954668}}, "cpl": {"value": 1.0872143839622046, "interval": {"low": 0.7962877514247326, "high": 1.3781410164996766}}, "pp": {"value": 1.0972525279169663, "interval": {"low": 0.8805257631713951, "high": 1.3135494477347323}}, "ppk": {"value": 1.0763103064234556, "interval": {"low": 0.8440477260863848, "high": 1.3085728867605264}}, "ppm_within": {"value": 1400.107877912342, "interval": {"low": 60.10745772746737, "high": 16502.190727137917}}, "ppm_overall": {"value": 1018.691253633423, "interval": {"low": 81.16996901242459, "high": 8240.965815329788}}}, "normality": {"a2": 0.18827509789304742, "a2_adjusted": 0.19126867194954683, "p_value": 0.8973016069747297}, "charts": [{"name": "I", "points": [{"index": 0, "value": -0.0226474, "lcl": -0.10523153574285089, "center": 0.0021872618399999995, "ucl": 0.10960605942285088}, {"index": 1, "value": 0.00503921, "lcl": -0.10523153574285089, "center": 0.0021872618399999995, "ucl": 0.10960605942285088}], "violations": []}, {"name": "MR", "points": [{"index": 1, "value": 0.02768661, "lcl": null, "center": 0.04040304444897958, "ucl": 0.13197783432902793}, {"index": 2, "value": 0.03278881, "lcl": null, "center": 0.04040304444897958, "ucl": 0.13197783432902793}], "violations": [{"index": 38, "rule": 1, "text": "point 38 (0.1564) is above the UCL 0.1320"}]}], "checks": [{"kind": "normality", "verdict": "pass", "sentence": "The values are consistent with a normal distribution (Anderson–Darling A² = 0.19, p = 0.90)."}, {"kind": "stability", "verdict": "warn", "sentence": "The process may not be stable: 1 point beyond the control limits of the MR chart (rule 1); a stable process gives such a signal now and then, so look at the chart before trusting the indices for future parts."}, {"kind": "data", "verdict": "warn", "sentence": "With 50 parts, Cpk = 1.05 is known to ±0.28 (95 % interval 0.77 to 1.33, ±27 %): a rough figure; about 200 parts would halve its width."}], "trusted_for": "The figures describe the parts measured and predict the process only if it is stable, which was not shown; with this much data, rely on the lower end of the Cpk interval rather than on Cpk itself.", "values": [-0.0226474, 0.00503921, -0.0277496, 0.0103401], "model": {"sigma": 0.03481422829120222, "mean": 0.0021872618399999995, "cp": 1.0972525279169663, "n": 50, "sigma_df": 49.0, "mean_se": 0.004923475381297128}}]}}
              schema: { $ref: "#/components/schemas/MeasurementSet" }
            text/csv:
              example: "characteristic,value,subgroup,time,unit\nfin_cant,0.02,A,,deg\nfin_cant,-0.03,A,,deg\nnozzle:magnitude,0.021,,2026-03-02T08:00,deg\nnozzle:magnitude,0.034,,2026-03-02T08:10,deg\npropellant:x,0.05,1,,deg\npropellant:y,-0.03,1,,deg\n"
              schema: { type: string, description: "The long layout, one row per value (a magnitude as name:magnitude, components as name:x and name:y rows)." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
    put:
      operationId: updateMeasurementSet
      tags: [measurement sets]
      summary: New data for a measurement set; the update is a new version and the old ones are kept
      description: >
        The whole set again (not a change to it), as JSON (`{"measurements"}`) or CSV, checked
        against the set's design as a POST is (422 naming the row and column, or the JSON path).
        The same data as the latest version write nothing and answer it. A goal keeps the version it
        read; a mix reads the latest unless it names a version.
      parameters:
        - { name: If-Match, in: header, required: false, schema: { type: string }, description: "The ETag of the version the change was made to (\"v3\"), or *; a stale one answers 412 and writes nothing." }
      requestBody:
        required: true
        content:
          application/json:
            schema: { $ref: "#/components/schemas/MeasurementSetUpdate" }
            examples:
              signed:
                summary: Twelve nozzle parts; the set no longer measures the warhead.
                value: {"measurements": {"nozzle": [0.012, -0.031, 0.004, 0.027, -0.018, 0.009, -0.022, 0.015, 0.001, -0.007, 0.019, -0.011]}}
          text/csv:
            schema: { $ref: "#/components/schemas/MeasurementCsv" }
            example: "characteristic,value,unit\nnozzle,0.01,deg\nnozzle,-0.02,deg\nnozzle,0.005,deg\n"
      responses:
        "200":
          description: The new version (or the latest, unchanged), with its report.
          headers:
            ETag: { $ref: "#/components/headers/SetVersionTag" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/MeasurementSet" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "412":
          description: If-Match names a version that is no longer the latest (field If-Match); nothing was written.
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/InvalidMeasurements" }
  /api/measurement-sets/{id}/versions:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: listMeasurementSetVersions
      tags: [measurement sets]
      summary: Every version of a measurement set, oldest first, without their data
      responses:
        "200":
          description: The versions (read one with ?version=N for its data and report).
          content:
            application/json:
              example: {"versions": [{"id": 2, "name": "nozzle and warhead, signed", "rocket_id": 1, "version": 1, "created_at": "2026-12-25T03:31:23.762Z", "parts": {"nozzle": 10, "warhead": 8}}, {"id": 2, "name": "nozzle and warhead, signed", "rocket_id": 1, "version": 2, "created_at": "2026-12-25T03:31:33.991Z", "parts": {"nozzle": 12}}, {"id": 2, "name": "nozzle and warhead, signed", "rocket_id": 1, "version": 3, "created_at": "2026-12-25T03:31:34.023Z", "parts": {"nozzle": 3}}]}
              schema:
                type: object
                required: [versions]
                properties:
                  versions:
                    type: array
                    items: { $ref: "#/components/schemas/MeasurementSetSummary" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/evaluations:
    get:
      operationId: listEvaluations
      tags: [evaluations]
      summary: The evaluations without their impacts, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorEvaluations"
      responses:
        "200":
          description: The evaluations (impacts null; read one for them).
          content:
            application/json:
              example: {"evaluations": [{"created_at": "2026-12-18T11:21:25.999Z", "id": 1, "impacts": null, "job": {"attempts": 1, "created_at": "2026-12-18T11:21:25.999Z", "error": null, "evaluation_id": 1, "finished_at": "2026-12-18T11:21:26.334Z", "id": 1, "progress": 1.0, "samples_done": 200, "samples_total": 200, "seconds_left": 0.0, "started_at": "2026-12-18T11:21:25.999Z", "state": "done"}, "request": {"mix": {"nozzle": "LQ", "propellant": "SQ", "warhead": "SQ", "warhead_chamber": "SQ"}, "model_version": "tolplan-model-4", "rocket_id": null, "samples": 200, "scenario": {"aim": {"range_m": 13700.0}, "azimuth_deg": 0.0, "earth": "rotating_sphere", "latitude_deg": 45.0, "longitude_deg": 0.0, "site_altitude_m": 0.0, "wind": {"from_deg": 0.0, "speed_m_s": 0.0}}, "seed": 1}, "result": {"characteristics": [{"cp": 1.165, "cpk": 1.165, "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "mean": 0.0, "name": "warhead", "ppm_out_of_spec": 474.06175534111344, "quality": "SQ", "sigma": 0.14306151645207438, "unit": "deg", "usl": 0.5}, {"cp": 1.165, "cpk": 1.1650000000000003, "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "mean": 0.0, "name": "warhead_chamber", "ppm_out_of_spec": 474.06175534111344, "quality": "SQ", "sigma": 0.09442060085836909, "unit": "deg", "usl": 0.33}], "dispersion": {"area_ci95_m2": [92527.79909378069, 112621.74048926233], "area_m2": 102081.54474527886, "correlation": 0.01951454642702196, "correlation_p": 0.7838743364783476, "drift": {"excess_kurtosis": 0.5797714693389842, "mean_m": 12.199641060902868, "pi95_m": [-126.44618587210469, 150.84546799391043], "sd_ci95_m": [63.86807561407942, 77.77295046250583], "sd_m": 70.13364832060611, "shapiro_p": 0.006029328025123217, "shapiro_w": 0.9800416481434787, "skewness": -0.16321158746180967}, "ellipse95_area_m2": 156472.0512007356, "n": 200, "range": {"excess_kurtosis": 0.7286952462350075, "mean_m": 13700.330092533008, "pi95_m": [13465.966277854071, 13934.693907211944], "sd_ci95_m": [107.96117105169702, 131.4656614802841], "sd_m": 118.55235546115892, "shapiro_p": 0.21917812998768277, "shapiro_w": 0.9906124624914849, "skewness": 0.1751417877863548}}, "ideal": {"drift_m": 15.076000038493753, "range_m": 13700.000003144572, "speed_m_s": 312.77843937820825, "time_s": 33.988001097801}, "mix": {"nozzle": "LQ", "propellant": "SQ", "warhead": "SQ", "warhead_chamber": "SQ"}, "qe_deg": 18.45208758397186, "samples": 200, "seed": 1}, "state": "done"}], "next": null}
              schema:
                type: object
                required: [evaluations, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
                  evaluations:
                    type: array
                    items: { $ref: "#/components/schemas/Evaluation" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createEvaluation
      tags: [evaluations]
      summary: Evaluate a quality mix
      description: >
        Answers 202 with a job, or 200 at once with the stored evaluation when the same request
        (the same canonical inputs and model version) was computed before.
      requestBody:
        required: true
        content:
          application/json:
            example: {"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 200, "seed": 1}
            examples:
              levels:
                summary: A level per characteristic of the reference rocket.
                value: {"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}, "samples": 200, "seed": 1}
              measured:
                summary: The eight-characteristic design (stored as rocket 1), four characteristics flown at the Cp and mean their measurement set (1) shows.
                value: {"rocket_id": 1, "mix": {"warhead": {"measured": 1}, "warhead_chamber": {"measured": 1}, "propellant": "SQ", "nozzle": {"measured": 1, "version": 1}, "fin_cant": "SQ", "fin_alignment": "SQ", "warhead_mass": "SQ", "impulse": {"measured": 1}}, "samples": 200}
            schema: { $ref: "#/components/schemas/EvaluationRequest" }
      responses:
        "200":
          description: Computed before; the stored evaluation.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Evaluation" }
        "202":
          description: Queued (or already running) as a job.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Accepted" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
  /api/evaluations/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getEvaluation
      tags: [evaluations]
      summary: An evaluation, its statistics and its impacts
      parameters:
        - { name: If-None-Match, in: header, required: false, schema: { type: string }, description: "The ETag of a finished answer held already: 304 without a body." }
      responses:
        "200":
          description: >
            The evaluation as JSON, or its impacts as CSV with the header Accept: text/csv. A finished
            one never changes: it carries a strong ETag and Cache-Control: public, max-age=31536000, immutable.
          headers:
            ETag: { description: "Strong; JSON and CSV have their own, and each its gzip form (\"…-gzip\"). Only on a finished evaluation.", schema: { type: string } }
            Cache-Control: { description: "immutable when finished, no-cache before.", schema: { type: string } }
            Content-Encoding: { description: "gzip when Accept-Encoding takes it; a finished answer's gzip is made once and kept.", schema: { type: string } }
            Vary: { description: "accept, accept-encoding on a finished answer.", schema: { type: string } }
          content:
            application/json:
              example: {"created_at": "2026-12-18T11:21:25.999Z", "id": 1, "job": {"attempts": 1, "created_at": "2026-12-18T11:21:25.999Z", "error": null, "evaluation_id": 1, "finished_at": "2026-12-18T11:21:26.334Z", "id": 1, "progress": 1.0, "samples_done": 200, "samples_total": 200, "seconds_left": 0.0, "started_at": "2026-12-18T11:21:25.999Z", "state": "done"}, "request": {"mix": {"nozzle": "LQ", "propellant": "SQ", "warhead": "SQ", "warhead_chamber": "SQ"}, "model_version": "tolplan-model-4", "rocket_id": null, "samples": 200, "scenario": {"aim": {"range_m": 13700.0}, "azimuth_deg": 0.0, "earth": "rotating_sphere", "latitude_deg": 45.0, "longitude_deg": 0.0, "site_altitude_m": 0.0, "wind": {"from_deg": 0.0, "speed_m_s": 0.0}}, "seed": 1}, "result": {"characteristics": [{"cp": 1.165, "cpk": 1.165, "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "mean": 0.0, "name": "warhead", "ppm_out_of_spec": 474.06175534111344, "quality": "SQ", "sigma": 0.14306151645207438, "unit": "deg", "usl": 0.5}, {"cp": 1.165, "cpk": 1.1650000000000003, "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "mean": 0.0, "name": "warhead_chamber", "ppm_out_of_spec": 474.06175534111344, "quality": "SQ", "sigma": 0.09442060085836909, "unit": "deg", "usl": 0.33}], "dispersion": {"area_ci95_m2": [92527.79909378069, 112621.74048926233], "area_m2": 102081.54474527886, "correlation": 0.01951454642702196, "correlation_p": 0.7838743364783476, "drift": {"excess_kurtosis": 0.5797714693389842, "mean_m": 12.199641060902868, "pi95_m": [-126.44618587210469, 150.84546799391043], "sd_ci95_m": [63.86807561407942, 77.77295046250583], "sd_m": 70.13364832060611, "shapiro_p": 0.006029328025123217, "shapiro_w": 0.9800416481434787, "skewness": -0.16321158746180967}, "ellipse95_area_m2": 156472.0512007356, "n": 200, "range": {"excess_kurtosis": 0.7286952462350075, "mean_m": 13700.330092533008, "pi95_m": [13465.966277854071, 13934.693907211944], "sd_ci95_m": [107.96117105169702, 131.4656614802841], "sd_m": 118.55235546115892, "shapiro_p": 0.21917812998768277, "shapiro_w": 0.9906124624914849, "skewness": 0.1751417877863548}}, "ideal": {"drift_m": 15.076000038493753, "range_m": 13700.000003144572, "speed_m_s": 312.77843937820825, "time_s": 33.988001097801}, "mix": {"nozzle": "LQ", "propellant": "SQ", "warhead": "SQ", "warhead_chamber": "SQ"}, "qe_deg": 18.45208758397186, "samples": 200, "seed": 1}, "state": "done", "impacts": [{"sample": 0, "range_m": 13673.51700780495, "drift_m": 35.56697712607775, "time_s": 33.888933299805856}, {"sample": 1, "range_m": 13855.104119876662, "drift_m": 32.30366643973889, "time_s": 34.577950098635725}]}
              schema: { $ref: "#/components/schemas/Evaluation" }
            text/csv:
              schema: { type: string, description: "sample,range_m,drift_m,time_s, one row per impact" }
        "304":
          description: The finished answer named by If-None-Match; no body.
          headers:
            ETag: { description: "The answer's tag.", schema: { type: string } }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "410":
          description: >
            The CSV of an evaluation whose impacts the retention policy dropped (serve --keep-days,
            tolplan prune), code `gone`: its JSON still answers the statistics, with `impacts` null
            and `impacts_pruned_at`. POST the same request to /api/evaluations to fly them again (a
            job; the same impacts, byte for byte, since each sample depends only on the seed and its
            index).
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
  /api/surfaces:
    get:
      operationId: listSurfaces
      tags: [surfaces]
      summary: The dispersion surfaces, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorSurfaces"
      responses:
        "200":
          description: The surfaces.
          content:
            application/json:
              example: {"next": null, "surfaces": [{"created_at": "2026-12-18T11:21:26.478Z", "id": 1, "request": {"method": "linear", "rocket_id": null, "samples": 1000, "scenario": {"aim": {"range_m": 13700.0}, "azimuth_deg": 0.0, "earth": "rotating_sphere", "latitude_deg": 45.0, "longitude_deg": 0.0, "site_altitude_m": 0.0, "wind": {"from_deg": 0.0, "speed_m_s": 0.0}}, "seed": 1}, "result": {"additive_max_abs_residual": 0.0, "additive_within_tolerance": true, "checks": [], "evaluations": [], "linear": {"baseline_fallback": false, "checks": [{"falls_back": false, "levels": [{"cp": 0.8335, "drift_variance_error": 1.0787402516809763e-05, "level": "LQ", "range_variance_error": 3.5554200976672945e-06}, {"cp": 1.165, "drift_variance_error": 2.382466180561593e-06, "level": "SQ", "range_variance_error": -1.0672972206027254e-07}], "name": "warhead", "share_at_worst": [0.013963468077414021, 0.013969506472982545], "shift_deviation": [0.0013977603290245666, 0.004040224489072288]}, {"falls_back": false, "levels": [{"cp": 0.8335, "drift_variance_error": 0.00015399112259495418, "level": "LQ", "range_variance_error": -0.0004290625559080219}, {"cp": 1.165, "drift_variance_error": 3.850510901259874e-05, "level": "SQ", "range_variance_error": -0.00026392064901337164}], "name": "warhead_chamber", "share_at_worst": [0.07655878931588389, 0.07654732501672538], "shift_deviation": [0.015142303216276621, 0.045304026343132964]}], "fallback": [], "flights_check": 16, "flights_sensitivities": 17, "sensitivities": [{"c_m_per_unit": [58.657903907374376, 48.587898763034744], "name": "warhead", "s_m_per_unit": [82.80165886331505, -34.04371688040243], "step": 0.1999600079984003, "unit": "deg", "vector": true}, {"c_m_per_unit": [204.9560145748685, 173.6032976674047], "name": "warhead_chamber", "s_m_per_unit": [295.8734623243302, -118.93193188472036], "step": 0.13197360527894422, "unit": "deg", "vector": true}], "surface": {"baseline_covariance_m2": 0.0, "baseline_drift_var_m2": 0.0, "baseline_range_var_m2": 0.0, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "covariance_m2_per_unit2": [15.594032566482156, 196.11876965610645], "drift_m2_per_unit2": [1759.8792826199551, 22141.45469141464], "method": "linear", "model_area_error": 0.00014505128817395748, "n": 1000, "pairs": [], "range_m2_per_unit2": [5148.432200661783, 64774.036809100275]}}, "max_abs_residual": 0.0, "pairs_fitted": false, "surface": {"baseline_covariance_m2": 0.0, "baseline_drift_var_m2": 0.0, "baseline_range_var_m2": 0.0, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "covariance_m2_per_unit2": [15.594032566482156, 196.11876965610645], "drift_m2_per_unit2": [1759.8792826199551, 22141.45469141464], "method": "linear", "model_area_error": 0.00014505128817395748, "n": 1000, "pairs": [], "range_m2_per_unit2": [5148.432200661783, 64774.036809100275]}, "tolerance": 0.05}, "runs_done": 0, "runs_total": 0, "state": "done"}]}
              schema:
                type: object
                required: [surfaces, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
                  surfaces:
                    type: array
                    items: { $ref: "#/components/schemas/Surface" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createSurface
      tags: [surfaces]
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
            example: {"method": "linear"}
            schema: { $ref: "#/components/schemas/SurfaceRequest" }
      responses:
        "200":
          description: Computed before; the stored surface.
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Surface" }
        "202":
          description: Its evaluations are queued or running.
          headers:
            Location: { $ref: "#/components/headers/Location" }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Surface" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
  /api/surfaces/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getSurface
      tags: [surfaces]
      summary: A dispersion surface, with its check against mixed plans when done
      responses:
        "200":
          description: The surface (state computing or done).
          content:
            application/json:
              example: {"created_at": "2026-12-18T11:21:26.478Z", "id": 1, "request": {"method": "linear", "rocket_id": null, "samples": 1000, "scenario": {"aim": {"range_m": 13700.0}, "azimuth_deg": 0.0, "earth": "rotating_sphere", "latitude_deg": 45.0, "longitude_deg": 0.0, "site_altitude_m": 0.0, "wind": {"from_deg": 0.0, "speed_m_s": 0.0}}, "seed": 1}, "result": {"additive_max_abs_residual": 0.0, "additive_within_tolerance": true, "checks": [], "evaluations": [], "linear": {"baseline_fallback": false, "checks": [{"falls_back": false, "levels": [{"cp": 0.8335, "drift_variance_error": 1.0787402516809763e-05, "level": "LQ", "range_variance_error": 3.5554200976672945e-06}, {"cp": 1.165, "drift_variance_error": 2.382466180561593e-06, "level": "SQ", "range_variance_error": -1.0672972206027254e-07}], "name": "warhead", "share_at_worst": [0.013963468077414021, 0.013969506472982545], "shift_deviation": [0.0013977603290245666, 0.004040224489072288]}, {"falls_back": false, "levels": [{"cp": 0.8335, "drift_variance_error": 0.00015399112259495418, "level": "LQ", "range_variance_error": -0.0004290625559080219}, {"cp": 1.165, "drift_variance_error": 3.850510901259874e-05, "level": "SQ", "range_variance_error": -0.00026392064901337164}], "name": "warhead_chamber", "share_at_worst": [0.07655878931588389, 0.07654732501672538], "shift_deviation": [0.015142303216276621, 0.045304026343132964]}], "fallback": [], "flights_check": 16, "flights_sensitivities": 17, "sensitivities": [{"c_m_per_unit": [58.657903907374376, 48.587898763034744], "name": "warhead", "s_m_per_unit": [82.80165886331505, -34.04371688040243], "step": 0.1999600079984003, "unit": "deg", "vector": true}, {"c_m_per_unit": [204.9560145748685, 173.6032976674047], "name": "warhead_chamber", "s_m_per_unit": [295.8734623243302, -118.93193188472036], "step": 0.13197360527894422, "unit": "deg", "vector": true}], "surface": {"baseline_covariance_m2": 0.0, "baseline_drift_var_m2": 0.0, "baseline_range_var_m2": 0.0, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "covariance_m2_per_unit2": [15.594032566482156, 196.11876965610645], "drift_m2_per_unit2": [1759.8792826199551, 22141.45469141464], "method": "linear", "model_area_error": 0.00014505128817395748, "n": 1000, "pairs": [], "range_m2_per_unit2": [5148.432200661783, 64774.036809100275]}}, "max_abs_residual": 0.0, "pairs_fitted": false, "surface": {"baseline_covariance_m2": 0.0, "baseline_drift_var_m2": 0.0, "baseline_range_var_m2": 0.0, "characteristics": [{"kind": "part_tilt", "label": "Warhead: explosive against the warhead's outer surface (δ_H)", "lsl": -0.5, "name": "warhead", "parts": ["explosive"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.5}, {"kind": "part_tilt", "label": "Warhead against the engine chamber (δ_HC)", "lsl": -0.33, "name": "warhead_chamber", "nose_force": true, "parts": ["nose_and_fuze", "warhead_case"], "pivot_station_m": 0.7, "unit": "deg", "usl": 0.33}], "covariance_m2_per_unit2": [15.594032566482156, 196.11876965610645], "drift_m2_per_unit2": [1759.8792826199551, 22141.45469141464], "method": "linear", "model_area_error": 0.00014505128817395748, "n": 1000, "pairs": [], "range_m2_per_unit2": [5148.432200661783, 64774.036809100275]}, "tolerance": 0.05}, "runs_done": 0, "runs_total": 0, "state": "done"}
              schema: { $ref: "#/components/schemas/Surface" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/surfaces/{id}/contributions:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      operationId: getContributions
      tags: [surfaces]
      summary: What drives the dispersion of any mix on a fitted surface (a Pareto table)
      description: >
        A mix's entries may take their quality from a measurement set of the surface's design
        (`{"measured": set}`). With measured entries or a target the answer carries `uncertainty`:
        the area's 95 % intervals with and without the measurements' uncertainty, and, with
        target_area_m2, how probable it is that a lot made by these processes meets it and which
        characteristic's parts would settle it.
      requestBody:
        required: true
        content:
          application/json:
            example: {"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}}
            examples:
              levels:
                summary: A level per characteristic of the reference rocket.
                value: {"mix": {"warhead": "SQ", "warhead_chamber": "SQ", "propellant": "SQ", "nozzle": "LQ"}}
              measured_with_target:
                summary: "On a surface of the eight-characteristic design: four characteristics as measured set 1 shows them (the nozzle at its version 1), and does the lot meet 120 000 m²?"
                value: {"mix": {"warhead": {"measured": 1}, "warhead_chamber": {"measured": 1}, "propellant": "SQ", "nozzle": {"measured": 1, "version": 1}, "fin_cant": "SQ", "fin_alignment": "SQ", "warhead_mass": "SQ", "impulse": {"measured": 1}}, "target_area_m2": 120000}
            schema:
              type: object
              required: [mix]
              additionalProperties: false
              properties:
                mix: { $ref: "#/components/schemas/RequestMix" }
                target_area_m2: { type: number, exclusiveMinimum: 0, description: "A target paper area, m²: the answer says how probable it is that the lot meets it." }
      responses:
        "200":
          description: Each term's share of the predicted range and drift variances and of the area, largest area share first.
          content:
            application/json:
              example: {"surface_id": 1, "method": "linear", "mix": {"fin_alignment": "SQ", "fin_cant": "SQ", "impulse": {"cp": 0.9324513645202236, "mean": -0.02285668799999996}, "nozzle": {"cp": 1.0972525279169663, "mean": 0.0021872618399999995}, "propellant": "SQ", "warhead": {"cp": 0.906691178172662, "mean": 0.12622566059999998}, "warhead_chamber": {"cp": 1.4095439880419607, "mean": 0.0003686658199999991}, "warhead_mass": "SQ"}, "range_sd_m": 130.89803876889778, "drift_sd_m": 52.66901028061754, "paper_area_m2": 83487.49049941228, "contributions": [{"name": "nozzle", "range_var_m2": 7271.925404977733, "drift_var_m2": 2485.5077945036455, "range_share": 0.4244075840670384, "drift_share": 0.8959934079654079, "area_share": 0.6602004960162231}, {"name": "impulse", "range_var_m2": 8852.4678379637, "drift_var_m2": 0.030079974117540688, "range_share": 0.5166519565189127, "drift_share": 1.0843441561795116e-05, "area_share": 0.25833139998023724}, {"name": "propellant", "range_var_m2": 437.71014495655, "drift_var_m2": 149.62227062827333, "range_share": 0.02554584856102651, "drift_share": 0.053936893082454, "area_share": 0.03974137082174026}], "measured": {"impulse": {"set_id": 1, "version": 1, "quality": {"sigma": 0.5362209966385391, "mean": -0.02285668799999996, "cp": 0.9324513645202236, "n": 50, "sigma_df": 49.0, "mean_se": 0.07583310058754397}}, "nozzle": {"set_id": 1, "version": 1, "quality": {"sigma": 0.03481422829120222, "mean": 0.0021872618399999995, "cp": 1.0972525279169663, "n": 50, "sigma_df": 49.0, "mean_se": 0.004923475381297128}}, "warhead": {"set_id": 1, "version": 1, "quality": {"sigma": 0.18381855992308793, "mean": 0.12622566059999998, "cp": 0.906691178172662, "n": 50, "sigma_df": 49.0, "mean_se": 0.02599587004591224}}, "warhead_chamber": {"set_id": 1, "version": 1, "quality": {"sigma": 0.07803942334059703, "mean": 0.0003686658199999991, "cp": 1.4095439880419607, "n": 50, "sigma_df": 49.0, "mean_se": 0.011036441088804779}}}, "uncertainty": {"area_m2": 83487.49049941228, "surface_interval": {"low": 83481.20783026484, "high": 83493.77364138386}, "capability_interval": {"low": 62883.019792049905, "high": 110843.29430964557}, "interval": {"low": 62883.01916377434, "high": 110843.29541710086}, "log_sd_surface": 3.8396446495712496e-05, "log_sd_capability": 0.14460502174543718, "terms": [{"characteristic": "nozzle", "n": 50, "share": 0.8671811677428469}, {"characteristic": "impulse", "n": 50, "share": 0.1302631455827092}, {"characteristic": "warhead_chamber", "n": 50, "share": 0.0025537283862678358}, {"characteristic": "warhead", "n": 50, "share": 1.9582881758964556e-06}], "target": {"target_area_m2": 120000.0, "probability_meets": 0.9939440646667902, "settled": true}}}
              schema:
                type: object
                required: [surface_id, method, mix, range_sd_m, drift_sd_m, paper_area_m2, contributions]
                properties:
                  surface_id: { type: integer }
                  method: { $ref: "#/components/schemas/SurfaceMethod" }
                  mix: { $ref: "#/components/schemas/QualityMix", description: "The mix, each measured entry as the quality its data show (Cp, and the mean when it is off the nominal)." }
                  range_sd_m: { type: number }
                  drift_sd_m: { type: number }
                  paper_area_m2: { type: number }
                  contributions: { type: array, items: { $ref: "#/components/schemas/Contribution" } }
                  measured:
                    type: object
                    description: The mix's measured entries, by characteristic; absent without them.
                    additionalProperties: { $ref: "#/components/schemas/MeasuredSource" }
                  uncertainty: { $ref: "#/components/schemas/AreaUncertainty", description: "With measured entries or a target; absent otherwise." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The surface is still being computed.
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
        "422": { $ref: "#/components/responses/Invalid" }
  /api/optimisations:
    get:
      operationId: listOptimisations
      tags: [optimisations]
      summary: The optimisation goals with their latest solutions in brief, oldest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorGoals"
        - { name: cost_table_id, in: query, required: false, schema: { type: integer, format: int64 }, description: "Only the goals on this cost table." }
      responses:
        "200":
          description: The goals.
          content:
            application/json:
              example: {"next": null, "optimisations": [{"cost_table_id": 1, "created_at": "2026-12-18T11:21:26.535Z", "id": 1, "latest": {"area_m2": 57073.562612652655, "cost": 151.0, "created_at": "2026-12-18T11:21:26.543Z", "feasible": true, "mix": {"nozzle": "SQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}, "reason": "created", "version": 1}, "name": "precision plan", "surface_id": 2}]}
              schema:
                type: object
                required: [optimisations, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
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
                        created_at: { type: string, format: date-time }
                        latest:
                          oneOf:
                            - { type: "null" }
                            - type: object
                              required: [version, reason, created_at, cost, mix, feasible, area_m2]
                              properties:
                                version: { type: integer }
                                reason: { $ref: "#/components/schemas/SolveReason" }
                                created_at: { type: string, format: date-time }
                                cost: { type: number }
                                mix: { $ref: "#/components/schemas/LevelMix" }
                                feasible: { type: boolean }
                                area_m2: { type: [number, "null"], description: "An area goal's predicted area; null for a sheet goal." }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
    post:
      operationId: createOptimisation
      tags: [optimisations]
      summary: Post a goal; its cheapest mix, proved
      parameters:
        - name: Idempotency-Key
          in: header
          required: false
          schema: { type: string, minLength: 1, maxLength: 255, pattern: "^[!-~]+$" }
          description: >
            Makes the POST safe to retry: the same key with the same body answers the goal the first
            request made (with Idempotent-Replayed: true); with another body, 422.
      description: >
        Stores the goal and fits (or finds) its dispersion surface, one per condition for a
        requirement sheet. With the surfaces cached the goal is solved at once (201); otherwise the
        surfaces' runs are jobs (202) and the goal is solved once the last of them finishes. Each
        solution submits a confirming Monte Carlo run of its mix (a sheet's on its binding condition).
        A goal gives one of target_area_m2 (the cheapest mix meeting one area), requirements (the
        cheapest meeting every requirement in every condition it names), or budget (the best
        worst-condition precision within a cost per rocket).
      requestBody:
        required: true
        content:
          application/json:
            example: {"name": "precision plan", "cost_table_id": 1, "target_area_m2": 60000.0, "samples": 200}
            examples:
              area:
                summary: The cheapest mix meeting the paper's area at 13.7 km.
                value: {"name": "precision plan", "cost_table_id": 1, "target_area_m2": 60000.0, "samples": 200}
              sheet:
                summary: Range PE at most 1/182 of the range and deflection PE at most 1/333, at 13.7 and 20 km.
                value: {"name": "two ranges", "cost_table_id": 1, "conditions": [{"name": "13.7 km", "range_m": 13700}, {"name": "20 km", "range_m": 20000}], "requirements": [{"kind": "pe_range", "max_fraction_of_range": 0.0055}, {"kind": "pe_deflection", "max_fraction_of_range": 0.003}]}
              box_and_cep:
                summary: A CEP everywhere and 90 % inside a 400 m by 200 m box at the far range only.
                value: {"cost_table_id": 1, "conditions": [{"name": "near", "range_m": 9000}, {"name": "far", "range_m": 20000, "site_altitude_m": 500}], "requirements": [{"kind": "cep", "max": 150}, {"kind": "box", "length_m": 400, "width_m": 200, "min_probability": 0.9, "conditions": ["far"]}]}
              budget:
                summary: The best worst-range CEP for 150 EUR a rocket.
                value: {"name": "best CEP for 150", "cost_table_id": 1, "conditions": [{"range_m": 13700}, {"range_m": 20000}], "budget": {"per_rocket": 150, "minimize": {"kind": "cep"}}}
              measured:
                summary: "From the measured line: the eight-characteristic design (rocket 1), its cost table (1) and measurement set 1. Four processes are as measured, each priced as the level named; which must improve for 90 000 m² to hold at 95 % confidence given the data? (It keeps the warhead and the propellant as measured.)"
                value: {"name": "from the measured line", "cost_table_id": 1, "rocket_id": 1, "target_area_m2": 90000, "measured": {"nozzle": {"measured": 1, "level": "LQ"}, "impulse": {"measured": 1, "level": "any_lot"}, "warhead": {"measured": 1, "level": "LQ"}, "propellant": {"measured": 1, "level": "LQ"}}}
            schema: { $ref: "#/components/schemas/GoalRequest" }
      responses:
        "201":
          description: Solved.
          headers:
            Location: { $ref: "#/components/headers/Location" }
            Idempotent-Replayed: { description: "true when an Idempotency-Key seen before answered the goal it made.", schema: { type: string, enum: ["true"] } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Goal" }
        "202":
          description: Stored; waiting for its surface.
          headers:
            Location: { $ref: "#/components/headers/Location" }
            Idempotent-Replayed: { description: "true when an Idempotency-Key seen before answered the goal it made.", schema: { type: string, enum: ["true"] } }
          content:
            application/json:
              schema: { $ref: "#/components/schemas/Goal" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "413": { $ref: "#/components/responses/PayloadTooLarge" }
        "422": { $ref: "#/components/responses/Invalid" }
        "429":
          description: The job queue is full; retry after the given seconds.
          headers:
            Retry-After:
              description: Seconds to wait.
              schema: { type: integer }
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
  /api/optimisations/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getOptimisation
      tags: [optimisations]
      summary: A goal with its latest solution
      responses:
        "200":
          description: The goal (state solved, solving, or waiting_for_surface). Reading a goal never solves it.
          content:
            application/json:
              example: {"cost_table_id": 1, "created_at": "2026-12-18T11:21:26.535Z", "id": 1, "name": "precision plan", "request": {"area_kind": "paper", "confidence": null, "confirm_seed": null, "cost_table_id": 1, "method": "linear", "name": "precision plan", "rocket_id": null, "samples": 200, "scenario": {"aim": {"range_m": 13700.0}, "azimuth_deg": 0.0, "earth": "rotating_sphere", "latitude_deg": 45.0, "longitude_deg": 0.0, "site_altitude_m": 0.0, "wind": {"from_deg": 0.0, "speed_m_s": 0.0}}, "seed": 1, "target_area_m2": 60000.0}, "solution": {"changes": {"previous_version": null}, "confirmation": {"area_m2": null, "confirmed": null, "evaluation_id": 2, "job": {"attempts": 1, "created_at": "2026-12-18T11:21:26.543Z", "error": null, "evaluation_id": 2, "finished_at": null, "id": 2, "progress": 0.0, "samples_done": 0, "samples_total": 200, "seconds_left": null, "started_at": "2026-12-18T11:21:26.545Z", "state": "running"}, "state": "running", "verdict": null}, "cost_table_version": 2, "created_at": "2026-12-18T11:21:26.543Z", "reason": "created", "result": {"area_ci95_m2": [57065.285219521546, 57081.8412064303], "area_kind": "paper", "area_m2": 57073.562612652655, "certificate": {"gap": 0.0, "lower_bound": 151.0, "method": "best-first branch and bound; bounds from the clarabel exponential-cone relaxation with costs under the lower convex hull of each step's levels in ln Cp", "nodes_explored": 21, "proved_optimal": true, "relaxations_solved": 7, "root_bound": 144.91515030374103}, "confidence": null, "constrained_area_m2": 57073.562612652655, "continuous": {"area_m2": 60000.00174887842, "cost": 143.5170683902025, "cp": {"nozzle": 1.1310533119387696, "propellant": 0.833500232090922, "warhead": 0.8335000220981581, "warhead_chamber": 1.143423662111792}, "curves": {"nozzle": {"alpha": -67.77975242455156, "beta": 139.31984007879248, "k": 1.4094018227047267}, "propellant": {"alpha": -15.579483751655886, "beta": 41.672637795265494, "k": 0.8679672980275129}, "warhead": {"alpha": -2.980529206190713, "beta": 17.973040439340988, "k": 1.0}, "warhead_chamber": {"alpha": -6.980529206190711, "beta": 17.973040439340988, "k": 1.0}}, "status": "solved"}, "contributions": [{"area_share": 0.7967809671750863, "drift_share": 0.7967727001286589, "drift_var_m2": 2195.445313520115, "name": "nozzle", "range_share": 0.7967892342215137, "range_var_m2": 6423.31210475264}, {"area_share": 0.10604577674536017, "drift_share": 0.10605032018938078, "drift_var_m2": 292.21342350144255, "name": "propellant", "range_share": 0.10604123330133955, "range_var_m2": 854.8508290688475}], "cost": 151.0, "currency": "EUR", "feasible": true, "gap": 0.0, "lower_bound": 151.0, "marginals": [{"area_saved_m2": 711.4332752428891, "cost_per_m2": 0.008433679178067054, "extra_cost": 6.0, "from_level": "LQ", "step": "warhead", "to_level": "SQ"}, {"area_saved_m2": 2440.5859527707216, "cost_per_m2": 0.004916852031528237, "extra_cost": 12.0, "from_level": "SQ", "step": "warhead_chamber", "to_level": "HQ"}], "mix": {"nozzle": "SQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}, "mix_cp": {"nozzle": 1.165, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 1.165}, "predicted": {"correlation": 0.005177186842466512, "drift_sd_m": 52.49211711946629, "ellipse95_area_ci95_m2": [88698.42914216327, 88724.1626511794], "ellipse95_area_m2": 88711.29496356935, "paper_area_ci95_m2": [57065.285219521546, 57081.8412064303], "paper_area_m2": 57073.562612652655, "range_sd_m": 89.78582624585434}, "proved_optimal": true, "runner_up": {"area_m2": 56362.129337409766, "cost": 157.0, "cp": {"nozzle": 1.165, "propellant": 0.8335, "warhead": 1.165, "warhead_chamber": 1.165}, "margin": 6.0, "mix": {"nozzle": "SQ", "propellant": "LQ", "warhead": "SQ", "warhead_chamber": "SQ"}}, "smallest_area_m2": 21527.02968639762, "surface_method": "linear", "target_area_m2": 60000.0, "tradeoff": [{"area_m2": 104338.60803476526, "cost": 80.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 0.8335}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "LQ"}}, {"area_m2": 100439.66702812248, "cost": 86.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 1.165}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}}]}, "round": 0, "version": 1}, "state": "solved", "surface": {"id": 2, "runs_done": 0, "runs_total": 0, "state": "done"}, "versions": 1}
              schema: { $ref: "#/components/schemas/Goal" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/optimisations/{id}/history:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getOptimisationHistory
      tags: [optimisations]
      summary: Every version of a goal's solution, oldest first, each with what changed
      responses:
        "200":
          description: The versions.
          content:
            application/json:
              example: {"id": 1, "versions": [{"changes": {"previous_version": null}, "confirmation": {"area_m2": null, "confirmed": null, "evaluation_id": 2, "job": {"attempts": 1, "created_at": "2026-12-18T11:21:26.543Z", "error": null, "evaluation_id": 2, "finished_at": null, "id": 2, "progress": 0.0, "samples_done": 0, "samples_total": 200, "seconds_left": null, "started_at": "2026-12-18T11:21:26.545Z", "state": "running"}, "state": "running", "verdict": null}, "cost_table_version": 2, "created_at": "2026-12-18T11:21:26.543Z", "reason": "created", "result": {"area_ci95_m2": [57065.285219521546, 57081.8412064303], "area_kind": "paper", "area_m2": 57073.562612652655, "certificate": {"gap": 0.0, "lower_bound": 151.0, "method": "best-first branch and bound; bounds from the clarabel exponential-cone relaxation with costs under the lower convex hull of each step's levels in ln Cp", "nodes_explored": 21, "proved_optimal": true, "relaxations_solved": 7, "root_bound": 144.91515030374103}, "confidence": null, "constrained_area_m2": 57073.562612652655, "continuous": {"area_m2": 60000.00174887842, "cost": 143.5170683902025, "cp": {"nozzle": 1.1310533119387696, "propellant": 0.833500232090922, "warhead": 0.8335000220981581, "warhead_chamber": 1.143423662111792}, "curves": {"nozzle": {"alpha": -67.77975242455156, "beta": 139.31984007879248, "k": 1.4094018227047267}, "propellant": {"alpha": -15.579483751655886, "beta": 41.672637795265494, "k": 0.8679672980275129}, "warhead": {"alpha": -2.980529206190713, "beta": 17.973040439340988, "k": 1.0}, "warhead_chamber": {"alpha": -6.980529206190711, "beta": 17.973040439340988, "k": 1.0}}, "status": "solved"}, "contributions": [{"area_share": 0.7967809671750863, "drift_share": 0.7967727001286589, "drift_var_m2": 2195.445313520115, "name": "nozzle", "range_share": 0.7967892342215137, "range_var_m2": 6423.31210475264}, {"area_share": 0.10604577674536017, "drift_share": 0.10605032018938078, "drift_var_m2": 292.21342350144255, "name": "propellant", "range_share": 0.10604123330133955, "range_var_m2": 854.8508290688475}], "cost": 151.0, "currency": "EUR", "feasible": true, "gap": 0.0, "lower_bound": 151.0, "marginals": [{"area_saved_m2": 711.4332752428891, "cost_per_m2": 0.008433679178067054, "extra_cost": 6.0, "from_level": "LQ", "step": "warhead", "to_level": "SQ"}, {"area_saved_m2": 2440.5859527707216, "cost_per_m2": 0.004916852031528237, "extra_cost": 12.0, "from_level": "SQ", "step": "warhead_chamber", "to_level": "HQ"}], "mix": {"nozzle": "SQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}, "mix_cp": {"nozzle": 1.165, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 1.165}, "predicted": {"correlation": 0.005177186842466512, "drift_sd_m": 52.49211711946629, "ellipse95_area_ci95_m2": [88698.42914216327, 88724.1626511794], "ellipse95_area_m2": 88711.29496356935, "paper_area_ci95_m2": [57065.285219521546, 57081.8412064303], "paper_area_m2": 57073.562612652655, "range_sd_m": 89.78582624585434}, "proved_optimal": true, "runner_up": {"area_m2": 56362.129337409766, "cost": 157.0, "cp": {"nozzle": 1.165, "propellant": 0.8335, "warhead": 1.165, "warhead_chamber": 1.165}, "margin": 6.0, "mix": {"nozzle": "SQ", "propellant": "LQ", "warhead": "SQ", "warhead_chamber": "SQ"}}, "smallest_area_m2": 21527.02968639762, "surface_method": "linear", "target_area_m2": 60000.0, "tradeoff": [{"area_m2": 104338.60803476526, "cost": 80.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 0.8335}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "LQ"}}, {"area_m2": 100439.66702812248, "cost": 86.0, "cp": {"nozzle": 0.8335, "propellant": 0.8335, "warhead": 0.8335, "warhead_chamber": 1.165}, "mix": {"nozzle": "LQ", "propellant": "LQ", "warhead": "LQ", "warhead_chamber": "SQ"}}]}, "round": 0, "version": 1}]}
              schema:
                type: object
                required: [id, versions]
                properties:
                  id: { type: integer }
                  versions:
                    type: array
                    items: { $ref: "#/components/schemas/SolutionVersion" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/jobs:
    get:
      operationId: listJobs
      tags: [jobs]
      summary: The jobs, newest first, a page at a time
      parameters:
        - $ref: "#/components/parameters/Limit"
        - $ref: "#/components/parameters/CursorJobs"
        - { name: state, in: query, required: false, schema: { type: string, enum: [queued, running, done, failed, cancelled] }, description: "Only the jobs in this state." }
      responses:
        "200":
          description: The jobs, newest first.
          content:
            application/json:
              example: {"jobs": [{"attempts": 1, "created_at": "2026-12-18T11:21:25.999Z", "error": null, "evaluation_id": 1, "finished_at": "2026-12-18T11:21:26.334Z", "id": 1, "progress": 1.0, "samples_done": 200, "samples_total": 200, "seconds_left": 0.0, "started_at": "2026-12-18T11:21:25.999Z", "state": "done"}], "next": null}
              schema:
                type: object
                required: [jobs, next]
                properties:
                  next: { $ref: "#/components/schemas/Next" }
                  jobs:
                    type: array
                    items: { $ref: "#/components/schemas/Job" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
  /api/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: getJob
      tags: [jobs]
      summary: A job's state, progress and time left
      responses:
        "200":
          description: The job.
          content:
            application/json:
              example: {"id": 1, "evaluation_id": 1, "state": "done", "samples_total": 200, "samples_done": 200, "attempts": 1, "error": null, "created_at": "2026-12-18T11:21:25.999Z", "started_at": "2026-12-18T11:21:25.999Z", "finished_at": "2026-12-18T11:21:26.334Z", "progress": 1.0, "seconds_left": 0.0}
              schema: { $ref: "#/components/schemas/Job" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
  /api/jobs/{id}/cancel:
    parameters:
      - $ref: "#/components/parameters/Id"
    post:
      operationId: cancelJob
      tags: [jobs]
      summary: Cancel a queued or running job
      responses:
        "200":
          description: Cancelled.
          content:
            application/json:
              example: {"id": 3, "evaluation_id": 3, "state": "cancelled", "samples_total": 100000, "samples_done": 0, "attempts": 0, "error": null, "created_at": "2026-12-18T11:21:26.593Z", "started_at": null, "finished_at": "2026-12-18T11:21:26.595Z", "progress": 0.0, "seconds_left": null}
              schema: { $ref: "#/components/schemas/Job" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
        "409":
          description: The job has already ended.
          content:
            application/problem+json:
              schema: { $ref: "#/components/schemas/Problem" }
  /api/jobs/{id}/events:
    parameters:
      - $ref: "#/components/parameters/Id"
    get:
      operationId: streamJobEvents
      tags: [jobs]
      summary: Live progress as server-sent events
      description: One `progress` event, whose data is a `Job`, each time the job's state or samples done change; the stream ends after a finished job's event.
      responses:
        "200":
          description: The event stream.
          content:
            text/event-stream:
              example: {"event": "progress", "data": "{\"id\": 1, \"evaluation_id\": 1, \"state\": \"done\", \"samples_total\": 200, \"samples_done\": 200, \"attempts\": 1, \"error\": null, \"created_at\": \"2026-12-18T11:21:25.999Z\", \"started_at\": \"2026-12-18T11:21:25.999Z\", \"finished_at\": \"2026-12-18T11:21:26.334Z\", \"progress\": 1.0, \"seconds_left\": 0.0}"}
              schema:
                description: "Each event is `event: progress` with the job as JSON in `data`."
                type: object
                required: [event, data]
                properties:
                  event: { type: string, const: progress }
                  data:
                    type: string
                    contentMediaType: application/json
                    contentSchema: { $ref: "#/components/schemas/Job" }
        "400": { $ref: "#/components/responses/BadRequest" }
        "401": { $ref: "#/components/responses/Unauthorized" }
        "503": { $ref: "#/components/responses/Unavailable" }
        "404": { $ref: "#/components/responses/NotFound" }
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    Limit:
      name: limit
      in: query
      required: false
      schema: { type: integer, minimum: 1, maximum: 100, default: 50 }
      description: Items on a page.
    CursorRockets:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(rockets\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `rockets.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorCostTables:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(cost_tables\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `cost_tables.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorMeasurementSets:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(measurement_sets\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `measurement_sets.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorEvaluations:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(evaluations\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `evaluations.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorSurfaces:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(surfaces\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `surfaces.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorGoals:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(goals\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `goals.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    CursorJobs:
      name: cursor
      in: query
      required: false
      schema: { type: string, pattern: "^(jobs\\.[0-9]{1,18})?$" }
      description: "The `next` of the page before: `jobs.` and the last id it showed (empty: the first page). A cursor of another list answers 400. Unknown parameters answer 400."
    Id:
      name: id
      in: path
      required: true
      schema: { type: integer, format: int64 }
  headers:
    Location:
      description: The path of the created or accepted resource.
      schema: { type: string }
    VersionTag:
      description: The cost table version's strong tag, "v3" for version 3; send it back in If-Match.
      schema: { type: string }
    SetVersionTag:
      description: The measurement set version's strong tag, "v3" for version 3 (a version's data never change); send it back in If-Match.
      schema: { type: string }
  responses:
    BadRequest:
      description: The body is not JSON of the right shape; `field` is the JSON path.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Invalid:
      description: >
        The input is well-formed but breaks a rule; `field` names it. Submissions that fly
        (evaluations, surfaces, goals) are refused this way, with nothing queued or stored, when the
        ideal rocket cannot fly the scenario or the rocket cannot fly with a characteristic's error
        at one of its limits (`design.characteristics[i].usl` or `.lsl`).
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    InvalidMeasurements:
      description: >
        The data break a rule, or the request around them does (a blank name, a rocket_id that names
        no stored design, a CSV body without ?name= or &rocket_id=); `field` names the first place at
        fault, and nothing is stored. For a CSV the row (the file's line, the header being row 1)
        and the column: `row 3, value`, `row 14, nozzle [deg]`, `row 1, column 2`, or `column nozzle`
        for a rule on a whole column; for JSON the path: `measurements.nozzle[1]` (a value),
        `measurements.nozzle` (a series), `measurements`, `name`, `rocket_id`.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    InvalidFiringTable:
      description: >
        The firing table breaks a rule, or the fit does not hold; `field` names the first place at
        fault, and nothing is stored. For a CSV the row (the file's line, the header being row 1) and
        the column: `row 3, range_m`, `row 1, column 3` (a column that is not one of the four);
        `firing_table` for a rule on the whole table (one elevation, too few observations, a fit that
        does not converge). For JSON the path: `points[2].range_m`, or `points`. A range that falls
        as the elevation rises below 45° names the later row, and the detail both. A fit that would
        leave the sane range names the parameter: `aerodynamics.drag_form_factor` or
        `motor.specific_impulse_m_s`.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Unauthorized:
      description: A token is required (Authorization Bearer) and was missing or wrong.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    NotFound:
      description: No such resource.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    PayloadTooLarge:
      description: The body is over 1 MiB.
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
    Unavailable:
      description: >
        The database is out of reach for now (stopped, restarting, or with no connection to spare):
        answered within the server's `--db-timeout-s` (2 s by default), code `unavailable`. Nothing
        was stored; retry after the given seconds.
      headers:
        Retry-After:
          description: Seconds to wait.
          schema: { type: integer }
      content:
        application/problem+json:
          schema: { $ref: "#/components/schemas/Problem" }
  schemas:
    Next:
      type: [string, "null"]
      description: The cursor of the next page, null on the last.
    Problem:
      type: object
      description: >
        An RFC 9457 problem. `type` is always about:blank, so `title` is the status's reason phrase;
        `detail` says what was wrong; `code` and `field` are extension members. Any route may answer
        a request head the server cannot parse with 400 (`bad_request`) and one over 64 KiB or 100
        fields with 431 (`header_too_large`), each with Connection: close.
      required: [type, title, status, detail, code]
      additionalProperties: false
      properties:
        type: { type: string, const: "about:blank" }
        title: { type: string }
        status: { type: integer, minimum: 400, maximum: 599 }
        detail: { type: string, minLength: 1 }
        code:
          type: string
          enum: [bad_request, invalid, unauthorized, not_found, method_not_allowed, not_acceptable, request_timeout, conflict, gone, precondition_failed, payload_too_large, uri_too_long, unsupported_media_type, header_too_large, queue_full, unavailable, internal, error]
        field: { type: string, description: "The field (JSON path), parameter or header at fault." }
    Health:
      type: object
      required: [status, database, queue_depth]
      properties:
        status: { type: string, enum: [ok, degraded] }
        database: { type: boolean }
        queue_depth: { type: [integer, "null"] }
    RocketDesign:
      type: object
      description: >
        A rocket design document; see `tolplan design` for the reference one. Validated by the server.
        This schema states the parts the API's rules depend on; the whole format, every field with its
        meaning, unit, frame and range, is the JSON Schema served at /api/schemas/design.json (generated
        from the server's own types, so it cannot drift from what the server reads), and
        docs/design-format.md. `aerodynamics` is either the coefficient tables against Mach or
        `{"from_geometry": {...}, "overrides": {...}}`.
      externalDocs:
        description: The design format's JSON Schema
        url: /api/schemas/design.json
      required: [name, length_m, reference_diameter_m, parts, motor, aerodynamics, launcher]
      properties:
        characteristics:
          type: array
          minItems: 1
          description: "The controlled characteristics (the process steps a mix and a cost table name). Required: a design that lists none is refused (422, design.characteristics), unless, as designs stored before characteristics were data did, it gives warhead_joint_station_m and propellant_pivot_station_m, which stand for the paper's four."
          items: { $ref: "#/components/schemas/Characteristic" }
        motor:
          type: object
          properties:
            temperature:
              type: object
              required: [reference_c, min_c, max_c, impulse_percent_per_c, burn_time_percent_per_c]
              additionalProperties: false
              description: "Optional. At propellant temperature T the specific impulse is specific_impulse_m_s·(1 + a·(T − reference_c)/100) and the burn time burn_time_s·(1 + b·(T − reference_c)/100), for T from min_c to max_c. A goal's condition with propellant_temp_c needs it."
              properties:
                reference_c: { type: number, description: "The temperature the motor's impulse and burn time are for, °C." }
                min_c: { type: number }
                max_c: { type: number }
                impulse_percent_per_c: { type: number, minimum: -2, maximum: 2, description: "a, percent per °C." }
                burn_time_percent_per_c: { type: number, minimum: -2, maximum: 2, description: "b, percent per °C (negative: a hot grain burns faster)." }
    DesignPreview:
      type: object
      required: [launch, burnout, mass_properties, centre_of_pressure, aerodynamics]
      properties:
        launch: { $ref: "#/components/schemas/MassPoint" }
        burnout: { $ref: "#/components/schemas/MassPoint" }
        mass_properties: { $ref: "#/components/schemas/MassProperties" }
        centre_of_pressure:
          type: array
          items:
            type: object
            required: [mach, cn_alpha_per_rad, cp_from_nose_m, static_margin_launch_calibres, static_margin_burnout_calibres]
            properties:
              mach: { type: number }
              cn_alpha_per_rad: { type: number }
              cp_from_nose_m: { type: number, description: "Centre of pressure, m aft of the nose tip." }
              static_margin_launch_calibres: { type: number, description: "(x_cp − x_cg)/d about the launch centre of gravity; > 0 is stable." }
              static_margin_burnout_calibres: { type: number }
        aerodynamics:
          type: object
          description: The coefficient tables the flight uses (the tables form of the design's aerodynamics; see /api/schemas/design.json).
          required: [drag_law, drag_form_factor, mach, cn_alpha_per_rad, cm_alpha_per_rad, cmq, cm_alpha_dot, clp, cl_delta_per_rad, cn_delta_warhead_per_rad, moment_reference_station_m, warhead_force_station_m, fin_cant_deg]
    MassPoint:
      type: object
      required: [mass_kg, cg_from_nose_m]
      properties:
        mass_kg: { type: number }
        cg_from_nose_m: { type: number, description: "Centre of gravity, m aft of the nose tip." }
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
        id: { type: [integer, "null"], description: "The stored rocket's id; null for the reference design." }
        name: { type: string }
        created_at: { type: string, format: date-time }
        design: { $ref: "#/components/schemas/RocketDesign" }
        mass_properties: { $ref: "#/components/schemas/MassProperties" }
    ReferenceRocket:
      description: "The reference design: a rocket that is not stored, so its id is null and no route reads it by id."
      allOf:
        - { $ref: "#/components/schemas/Rocket" }
        - { type: object, properties: { id: { type: "null" } } }
    ThrustProfile:
      type: object
      required: [time_fraction, relative_thrust]
      additionalProperties: false
      description: "Relative thrust against the fraction of burn time, linearly interpolated; a design's motor rescales it to its total impulse."
      properties:
        time_fraction: { type: array, minItems: 2, items: { type: number, minimum: 0, maximum: 1 }, description: "From 0 to 1, strictly increasing." }
        relative_thrust: { type: array, minItems: 2, items: { type: number, minimum: 0 }, description: "One a point, >= 0; only the shape matters." }
    Motor:
      type: object
      required: [burn_time_s, specific_impulse_m_s, nozzle_station_m, nozzle_exit_radius_m, thrust_profile]
      description: "A design's motor block, as in RocketDesign.motor."
      properties:
        burn_time_s: { type: number, exclusiveMinimum: 0 }
        specific_impulse_m_s: { type: number, exclusiveMinimum: 0, description: "Total impulse = this × the design's propellant mass." }
        nozzle_station_m: { type: number }
        nozzle_exit_radius_m: { type: number, minimum: 0 }
        thrust_profile: { $ref: "#/components/schemas/ThrustProfile" }
        temperature: { type: object, description: "The design's temperature coefficients, kept as they were." }
    PropellantMasses:
      type: object
      required: [file_kg, design_kg, difference_percent, max_difference_percent]
      additionalProperties: false
      properties:
        file_kg: { type: [number, "null"], description: "The file's (a .eng header's); null for a CSV." }
        design_kg: { type: number, description: "The design's propellant parts'." }
        difference_percent: { type: [number, "null"], description: "(file − design) / design, percent; null without the file's." }
        max_difference_percent: { type: number, description: "How far apart they may be (2)." }
    ThrustImport:
      type: object
      required: [name, burn_time_s, total_impulse_n_s, propellant_mass_kg, average_thrust_n, max_thrust_n, profile, points, leading_zero_added, rocket]
      additionalProperties: false
      properties:
        name: { type: string, description: "A .eng header's motor name; for a CSV the query's name." }
        burn_time_s: { type: number, exclusiveMinimum: 0, description: "The last point's time." }
        total_impulse_n_s: { type: number, exclusiveMinimum: 0, description: "The trapezoid rule over the points (the ignition point included)." }
        propellant_mass_kg: { type: [number, "null"], description: "A .eng header's; null for a CSV." }
        average_thrust_n: { type: number, description: "total_impulse_n_s / burn_time_s." }
        max_thrust_n: { type: number, exclusiveMinimum: 0 }
        profile: { $ref: "#/components/schemas/ThrustProfile" }
        points: { type: integer, minimum: 2, description: "How many points the file gives." }
        leading_zero_added: { type: boolean, description: "Whether the ignition point (0 s, 0 N) was put before the file's first, which came after 0 s." }
        rocket:
          description: "With rocket_id: the curve applied to that stored design; null without."
          oneOf:
            - type: "null"
            - type: object
              required: [rocket_id, motor, propellant]
              additionalProperties: false
              properties:
                rocket_id: { type: integer }
                motor: { $ref: "#/components/schemas/Motor" }
                propellant: { $ref: "#/components/schemas/PropellantMasses" }
    RocketList:
      type: object
      required: [rockets, next]
      properties:
        next: { $ref: "#/components/schemas/Next" }
        rockets:
          type: array
          items:
            type: object
            required: [id, name, created_at]
            properties:
              id: { type: integer }
              name: { type: string }
              created_at: { type: string, format: date-time }
    FiringPoint:
      type: object
      description: One round (or the mean of rounds) at one elevation. Repeated elevations are allowed.
      required: [elevation_deg, range_m]
      additionalProperties: false
      properties:
        elevation_deg: { type: number, description: "Quadrant elevation, degrees: from 0.5 to 85 (422 outside)." }
        range_m: { type: number, description: "Range along the line of fire, m (> 0)." }
        time_of_flight_s: { type: [number, "null"], description: "From ignition to the impact, s (> 0), if measured." }
        burnout_speed_m_s: { type: [number, "null"], description: "Speed at the end of the burn, m/s (> 0), if measured." }
    FiringTableRequest:
      type: object
      required: [points]
      additionalProperties: false
      properties:
        points:
          type: array
          description: "At most 100 points, at 2 distinct elevations or more (checked with 422)."
          items: { $ref: "#/components/schemas/FiringPoint" }
    FiringTableCsv:
      type: string
      description: >
        UTF-8 CSV with a header of exactly these column names, in any order: elevation_deg and
        range_m (required), time_of_flight_s and burnout_speed_m_s (optional: the column may be
        absent, or a row's cell empty). Blank rows and a byte-order mark are skipped. A bad cell is
        refused with 422 and its row (the file's line, the header being row 1) and column as the
        field (`row 3, range_m`).
    Calibration:
      type: object
      required: [rocket_id, name, from_rocket_id, fit]
      properties:
        rocket_id: { type: integer, description: "The calibrated design's stored rocket (GET /api/rockets/{rocket_id})." }
        name: { type: string, description: "Its name: the design's, with \" (calibrated)\" added once." }
        from_rocket_id: { type: integer, description: "The rocket the fit started from (unchanged)." }
        fit: { $ref: "#/components/schemas/FiringTableFit" }
    FiringTableFit:
      type: object
      required: [parameters, correlation, observations, degrees_of_freedom, points, rms, iterations, flights, converged, spin]
      properties:
        parameters:
          type: array
          description: The drag form factor, then the specific impulse.
          minItems: 2
          maxItems: 2
          items: { $ref: "#/components/schemas/FittedParameter" }
        correlation: { type: number, description: "The correlation of the two estimates: near ±1, the table tells them apart poorly." }
        interval_note: { type: string, description: "Present when there are no intervals (n = 2): why." }
        observations: { type: integer, description: "n: every range, time of flight and burn-out speed of the table." }
        degrees_of_freedom: { type: integer, description: "n − 2." }
        points:
          type: array
          items: { $ref: "#/components/schemas/PointResidual" }
        rms:
          type: object
          required: [relative, range_m]
          description: Root-mean-square residuals, of the relative ones the fit minimised and of each quantity in its unit.
          properties:
            relative: { type: number }
            range_m: { type: number }
            time_of_flight_s: { type: number }
            burnout_speed_m_s: { type: number }
        iterations: { type: integer, description: "Jacobians computed." }
        flights: { type: integer, description: "Flights flown, the Jacobians' included." }
        converged: { type: boolean, const: true, description: "Always true: a fit that does not converge is refused (422)." }
        spin: { type: string, description: "Why the spin (groove lead, fin cant) is not fitted." }
    FittedParameter:
      type: object
      required: [name, start, value, standard_error, interval_95, sane_range]
      properties:
        name: { type: string, enum: [aerodynamics.drag_form_factor, motor.specific_impulse_m_s] }
        start: { type: number, description: "The design's value, where the fit started." }
        value: { type: number }
        standard_error: { type: [number, "null"], description: "Null when it cannot be estimated (n = 2)." }
        interval_95:
          type: [array, "null"]
          description: "[low, high]; null when it cannot be estimated (n = 2)."
          items: { type: number }
          minItems: 2
          maxItems: 2
        sane_range:
          type: array
          items: { type: number }
          minItems: 2
          maxItems: 2
    Residual:
      type: object
      required: [observed, fitted, difference]
      properties:
        observed: { type: number }
        fitted: { type: number, description: "As the calibrated design flies it." }
        difference: { type: number, description: "observed − fitted, in the quantity's unit." }
    PointResidual:
      type: object
      required: [row, elevation_deg, range_m]
      properties:
        row: { type: string, description: "Its place in the table: `row 4` (CSV) or `points[2]` (JSON)." }
        elevation_deg: { type: number }
        range_m: { $ref: "#/components/schemas/Residual" }
        time_of_flight_s: { $ref: "#/components/schemas/Residual" }
        burnout_speed_m_s: { $ref: "#/components/schemas/Residual" }
    CostTable:
      type: object
      required: [currency, steps]
      additionalProperties: false
      properties:
        currency: { type: string, minLength: 1, maxLength: 12, pattern: "\\S", description: "A currency code: 1 to 12 characters once white space at either end is trimmed." }
        steps:
          type: array
          minItems: 1
          items:
            type: object
            required: [step, levels]
            additionalProperties: false
            properties:
              step: { $ref: "#/components/schemas/Step" }
              levels:
                type: array
                minItems: 1
                items:
                  type: object
                  required: [level, cp, cost]
                  additionalProperties: false
                  properties:
                    level: { type: string, minLength: 1, pattern: "\\S", description: "Not blank; each level once in its step." }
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
        created_at: { type: string, format: date-time }
        table: { $ref: "#/components/schemas/CostTable" }
    MeasurementSetRequest:
      type: object
      required: [name, rocket_id, measurements]
      additionalProperties: false
      properties:
        name: { type: string, minLength: 1, pattern: "\\S", description: "Not blank (trimmed)." }
        rocket_id: { type: integer, format: int64, description: "The stored design the parts are of (422, field rocket_id, when there is none)." }
        measurements: { $ref: "#/components/schemas/MeasurementsInput" }
    MeasurementSetUpdate:
      type: object
      required: [measurements]
      additionalProperties: false
      properties:
        measurements: { $ref: "#/components/schemas/MeasurementsInput" }
    MeasurementsInput:
      type: object
      description: >
        The measured series by characteristic: each name once, each a characteristic of the set's
        design (422, field measurements.<name>, otherwise), at least one. Values in the
        characteristic's unit, in production order (the control charts' order).
      minProperties: 1
      propertyNames: { pattern: "^[a-z0-9_]{1,64}$" }
      additionalProperties: { $ref: "#/components/schemas/MeasuredSeriesInput" }
    MeasuredSeriesInput:
      description: >
        One characteristic's measured parts: an array of signed values, or an object with exactly
        one of values (signed), magnitudes (the size of a tilt or offset: a runout) and components
        (a tilt or offset read in two perpendicular planes, [x, y] per part), and optionally a
        subgroup label and a time per value. Magnitudes and components only for a tilt or an offset
        (part_tilt, thrust_tilt, part_offset, thrust_offset). At least two values, not all equal
        (otherwise no spread, and no Cp, can be computed); the field of a bad value is its path,
        measurements.<name>[i].
      oneOf:
        - { type: array, minItems: 2, items: { type: number }, description: "Signed values δ, in the characteristic's unit." }
        - type: object
          additionalProperties: false
          properties:
            values: { type: array, minItems: 2, items: { type: number }, description: "Signed values δ (a tilt in the plane of its largest reading), in the characteristic's unit." }
            magnitudes: { type: array, minItems: 2, items: { type: number, minimum: 0 }, description: "|δ| per part, ≥ 0: judged half-normal against the one-sided limit (USL − LSL)/2." }
            components:
              type: array
              minItems: 2
              items: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
              description: "[x, y] per part, in the characteristic's unit: its magnitude is √(x² + y²)."
            subgroups:
              type: array
              items: { type: [string, integer] }
              description: "A label per value (strings or whole numbers), if the parts were measured in subgroups; values are grouped by label in the order the labels first appear. No subgroup of one value among larger ones."
            times: { type: array, items: { type: string }, description: "A time per value, kept as written." }
          oneOf:
            - { required: [values], not: { anyOf: [{ required: [magnitudes] }, { required: [components] }] } }
            - { required: [magnitudes], not: { anyOf: [{ required: [values] }, { required: [components] }] } }
            - { required: [components], not: { anyOf: [{ required: [values] }, { required: [magnitudes] }] } }
    MeasurementCsv:
      type: string
      description: >
        UTF-8 CSV in one of two layouts, told apart by the header. Long: characteristic,value and
        optionally subgroup, time, unit and part, in any order, one row per value. Wide: one column
        per characteristic (its header may carry the unit in brackets, `nozzle [deg]`, which is
        checked) and optionally subgroup, time and part, one row per part. A characteristic's name
        says how it was measured: `nozzle` the signed value, `nozzle:magnitude` its size (runout),
        `nozzle:x` with `nozzle:y` its two components (in the long layout the k-th :x row pairs with
        the k-th :y). A part column (a serial) is not read; blank rows are skipped; a byte-order mark
        is skipped; a file whose header is separated by semicolons is read as the European export
        (`;` between cells and a decimal comma). A bad cell is refused with 422 and its row (the
        file's line, the header being row 1) and column as the field (`row 3, value`,
        `row 14, nozzle [deg]`).
    MeasuredSeries:
      type: object
      required: [form, values]
      description: A characteristic's series as stored (the JSON and CSV forms both come to this); components have both.
      if: { properties: { form: { const: components } } }
      then: { required: [y] }
      properties:
        form:
          type: string
          enum: [signed, magnitude, components]
          description: "signed: the signed value per part; magnitude: the size of a tilt or offset; components: two perpendicular components (values the x, y the y)."
        values: { type: array, items: { type: number }, description: "The signed values or the magnitudes; for components, the x components. In the characteristic's unit, in production order." }
        y: { type: array, items: { type: number }, description: "components only: the y component of each part." }
        subgroups: { type: array, items: { type: string }, description: "A subgroup label per value (whole numbers as strings); absent without subgroups." }
        times: { type: array, items: { type: string }, description: "A time per value, as written; absent without times." }
    MeasurementSet:
      type: object
      required: [id, name, rocket_id, version, created_at, measurements, capability]
      description: One version of a measurement set, its data as stored and its capability report.
      properties:
        id: { type: integer }
        name: { type: string }
        rocket_id: { type: integer, description: "The stored design the parts are of." }
        version: { type: integer, minimum: 1 }
        created_at: { type: string, format: date-time, description: "When this version was stored." }
        measurements:
          type: object
          description: Characteristic name to its series.
          additionalProperties: { $ref: "#/components/schemas/MeasuredSeries" }
        capability: { $ref: "#/components/schemas/CapabilityReport" }
    MeasurementSetSummary:
      type: object
      required: [id, name, rocket_id, version, created_at, parts]
      description: A version of a measurement set without its data and report.
      properties:
        id: { type: integer }
        name: { type: string }
        rocket_id: { type: integer }
        version: { type: integer, minimum: 1 }
        created_at: { type: string, format: date-time }
        parts:
          type: object
          description: Characteristic name to the number of parts measured.
          additionalProperties: { type: integer, minimum: 0 }
    CapabilityReport:
      type: object
      required: [confidence, characteristics]
      description: >
        A set's capability report: one entry per measured characteristic, in the design's order.
        A signed series is judged against the characteristic's two limits; a magnitude (or the size
        of two components) against the one-sided upper limit of its size, (USL − LSL)/2.
      properties:
        confidence: { type: number, description: "The confidence of every interval the report states (0.95)." }
        characteristics: { type: array, items: { $ref: "#/components/schemas/CharacteristicCapability" } }
        not_computed:
          type: array
          description: "A characteristic whose figures could not be computed, with the reason (values that overflow, a spread of 0 within every subgroup; or a design changed under a stored set). Absent when empty."
          items:
            type: object
            required: [characteristic, reason]
            properties:
              characteristic: { type: string }
              reason: { type: string }
    CharacteristicCapability:
      type: object
      required: [characteristic, label, unit, form, lsl, usl, figures, normality, charts, checks, trusted_for, values, model]
      properties:
        characteristic: { type: string }
        label: { type: string }
        unit: { type: string, enum: [deg, mm, kg, percent] }
        form: { type: string, enum: [signed, magnitude, components] }
        lsl: { type: [number, "null"], description: "The lower limit the figures are judged against, in unit; null for a magnitude (one-sided)." }
        usl: { type: [number, "null"], description: "The upper limit, in unit: the characteristic's usl for signed values, the half-width (USL − LSL)/2 of its limits for a magnitude." }
        figures: { $ref: "#/components/schemas/Figures" }
        normality: { $ref: "#/components/schemas/AndersonDarling" }
        charts: { type: array, items: { $ref: "#/components/schemas/Chart" }, description: "I and MR charts of individuals, or X̄ and S with subgroups." }
        checks: { type: array, items: { $ref: "#/components/schemas/Check" }, description: "Normality, stability and amount of data, each with its verdict in a sentence." }
        trusted_for: { type: string, description: "One sentence: what the figures can be trusted for, given the checks." }
        values: { type: array, items: { type: number }, description: "The values the figures read (magnitudes for components), in production order (grouped by subgroup with subgroups), in unit." }
        model: { $ref: "#/components/schemas/MeasuredQuality" }
    Figures:
      type: object
      required: [n, mean, sigma_within, within_method, within_df, sigma_overall, overall_df, confidence, cp, cpk, cpu, cpl, pp, ppk, ppm_within, ppm_overall]
      description: >
        The capability figures of one characteristic, each index with its two-sided interval at
        `confidence`. Cp, Cpk, Cpu and Cpl use sigma_within; Pp and Ppk sigma_overall. Cp, Cpl and Pp
        need both limits (null for a magnitude); Cpk (Ppk) is the smaller of the Cpu and Cpl (Ppu,
        Ppl) the limits allow.
      properties:
        n: { type: integer, description: "Number of values." }
        mean: { type: number, description: "The mean of the values (of the magnitudes, for a magnitude or components), in unit." }
        sigma_within: { type: number, description: "Short-term σ, in unit: the subgroups' pooled s_p/c4, the individuals' MR̄/d₂, or a magnitude's half-normal RMS √(Σr²/n) (then equal to sigma_overall)." }
        within_method: { type: string, enum: [pooled, moving_range, half_normal] }
        within_df: { type: number, description: "Degrees of freedom of sigma_within (effective, for the moving range)." }
        sigma_overall: { type: number, description: "Long-term σ of all the values, in unit." }
        overall_df: { type: number }
        confidence: { type: number, description: "The confidence level of every interval, 0.95." }
        cp: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }], description: "(USL − LSL)/(6 sigma_within)." }
        cpk: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }], description: "min(Cpu, Cpl), Bissell's interval." }
        cpu: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }], description: "(USL − mean)/(3 sigma_within); a magnitude's USL/(3 sigma_within)." }
        cpl: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }], description: "(mean − LSL)/(3 sigma_within)." }
        pp: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }] }
        ppk: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/Estimate" }] }
        ppm_within: { $ref: "#/components/schemas/Estimate", description: "Expected parts per million outside the limits under the normal model with the mean and sigma_within." }
        ppm_overall: { $ref: "#/components/schemas/Estimate", description: "The same with sigma_overall." }
    Estimate:
      type: object
      required: [value, interval]
      description: A figure and its two-sided confidence interval (at the report's confidence).
      properties:
        value: { type: number }
        interval: { $ref: "#/components/schemas/Interval" }
    Interval:
      type: object
      required: [low, high]
      description: A confidence interval, in the unit of its figure.
      properties:
        low: { type: number }
        high: { type: number }
    AndersonDarling:
      type: object
      required: [a2, a2_adjusted, p_value]
      description: "The Anderson–Darling goodness-of-fit test against the normal (signed values; D'Agostino & Stephens' p) or the half-normal (magnitudes; a seeded parametric bootstrap's p)."
      properties:
        a2: { type: number, description: "A² with the fitted distribution." }
        a2_adjusted: { type: number, description: "A*² = A²(1 + 0.75/n + 2.25/n²) for the normal; A² itself for the half-normal." }
        p_value: { type: number, minimum: 0, maximum: 1, description: "The normality check fails below 0.05." }
    Chart:
      type: object
      required: [name, points, violations]
      description: A control chart.
      properties:
        name: { type: string, enum: [I, MR, Xbar, S] }
        points: { type: array, items: { $ref: "#/components/schemas/ChartPoint" } }
        violations: { type: array, items: { $ref: "#/components/schemas/Violation" } }
    ChartPoint:
      type: object
      required: [index, value, lcl, center, ucl]
      description: One plotted point (a value, a moving range, a subgroup's mean or standard deviation) and the limits at it, in unit.
      properties:
        index: { type: integer, minimum: 0, description: "0-based: the value's position (from 1 on the MR chart), or the subgroup's." }
        value: { type: number }
        lcl: { type: [number, "null"], description: "null where the lower limit is 0 or below (the MR chart; the S chart of subgroups of 5 or fewer)." }
        center: { type: number }
        ucl: { type: number }
    Violation:
      type: object
      required: [index, rule, text]
      description: A run-rule violation, at the index of the point that completes it.
      properties:
        index: { type: integer, minimum: 0 }
        rule: { type: integer, enum: [1, 2, 3], description: "Nelson's (Minitab's) tests: 1 a point beyond the 3σ limits, 2 nine points in a row on one side of the centre line, 3 six points in a row steadily rising or falling." }
        text: { type: string }
    Check:
      type: object
      required: [kind, verdict, sentence]
      properties:
        kind: { type: string, enum: [normality, stability, data] }
        verdict: { $ref: "#/components/schemas/Verdict" }
        sentence: { type: string, description: "The verdict in words, with its figures." }
    Verdict:
      type: string
      enum: [pass, warn, fail]
    MeasuredQuality:
      type: object
      required: [sigma, mean, cp, n, sigma_df, mean_se]
      description: What a plan takes from a measured characteristic, and how sure each figure is.
      properties:
        sigma: { type: number, description: "σ of the made value, in the characteristic's unit: the overall σ (for a magnitude the half-normal scale)." }
        mean: { type: number, description: "The process mean, in unit (the nominal for a magnitude, whose direction is random)." }
        cp: { type: number, description: "(USL − LSL)/(6 sigma): the quality a mix gives the characteristic." }
        n: { type: integer, description: "Parts measured." }
        sigma_df: { type: number, description: "Degrees of freedom of σ² (n − 1 for signed values, n for magnitudes)." }
        mean_se: { type: number, description: "The standard error of the mean (0 when the mean is not estimated)." }
    MeasuredRef:
      type: object
      required: [measured]
      additionalProperties: false
      description: "A characteristic's quality taken from a measurement set: the Cp of its overall σ and its mean (422, field mix.<name>, when the set is of another stored design, does not measure the characteristic, or shows a Cp outside 0.1 to 10)."
      properties:
        measured: { type: integer, format: int64, description: "The measurement set's id." }
        version: { type: [integer, "null"], format: int64, description: "Its version; the latest when absent (the answer names the version read)." }
        level: { type: [string, "null"], description: "Goals only: the cost table's level the current process is priced as (ignored in a mix)." }
    MixEntry:
      description: A quality as given, or one taken from a measurement set.
      oneOf:
        - { $ref: "#/components/schemas/QualitySpec" }
        - { $ref: "#/components/schemas/MeasuredRef" }
    RequestMix:
      type: object
      description: "Characteristic name to its quality, or to {\"measured\": set} for the quality the set's data show. An evaluation's mix names every characteristic of the design, each once; measured entries need the set's design (rocket_id)."
      propertyNames: { pattern: "^[a-z0-9_]{1,64}$" }
      additionalProperties: { $ref: "#/components/schemas/MixEntry" }
    MeasuredSource:
      type: object
      required: [set_id, version, quality]
      description: "A measured entry of a mix: the set and version read, and the quality its data show."
      properties:
        set_id: { type: integer }
        version: { type: integer, minimum: 1 }
        quality: { $ref: "#/components/schemas/MeasuredQuality" }
    AreaUncertainty:
      type: object
      required: [area_m2, surface_interval, capability_interval, interval, log_sd_surface, log_sd_capability, terms]
      description: >
        The paper's area of the mix with its 95 % intervals: the surface's own, that of the capability
        estimates of the measured characteristics (their σ and mean carried to ln A by the delta
        method), and both together.
      properties:
        area_m2: { type: number, description: "The paper's area, m²." }
        surface_interval: { $ref: "#/components/schemas/Interval", description: "m², without the measurements' uncertainty (the surface's)." }
        capability_interval: { $ref: "#/components/schemas/Interval", description: "m², from the capability estimates alone." }
        interval: { $ref: "#/components/schemas/Interval", description: "m², with both." }
        log_sd_surface: { type: number, description: "Standard deviation of ln A from the surface." }
        log_sd_capability: { type: number, description: "Standard deviation of ln A from the capability estimates." }
        terms: { type: array, items: { $ref: "#/components/schemas/CapabilityTerm" }, description: "The measured characteristics, largest share of the uncertainty first." }
        target: { $ref: "#/components/schemas/TargetAnswer" }
    CapabilityTerm:
      type: object
      required: [characteristic, n, share]
      properties:
        characteristic: { type: string }
        n: { type: integer, description: "Parts measured." }
        share: { type: number, description: "Its share of Var(ln A) from the capability estimates (the shares add to 1)." }
    TargetAnswer:
      type: object
      required: [target_area_m2, probability_meets, settled]
      description: Whether the lot meets the target area.
      properties:
        target_area_m2: { type: number }
        probability_meets: { type: number, minimum: 0, maximum: 1, description: "P(true area ≤ target | the data): Φ((ln T − ln A)/sd), with the combined sd." }
        settled: { type: boolean, description: "Whether the 95 % interval lies on one side of the target." }
        more_parts: { $ref: "#/components/schemas/MoreParts" }
    MoreParts:
      type: object
      required: [characteristic, parts]
      description: "When the target is not settled: the measured characteristic whose uncertainty counts most, and about how many more of its parts would settle it (the estimates held where they are)."
      properties:
        characteristic: { type: string }
        parts: { type: [integer, "null"], minimum: 1, description: "Parts to measure beyond those measured; null when no number of them would settle it (the others' uncertainty, or the surface's, leaves it open)." }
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
          description: "Exactly one of level and cp; at most one of mean and cpk."
          properties:
            level: { type: string, enum: [LQ, SQ, HQ, lq, sq, hq, low, standard, high] }
            cp: { type: number, minimum: 0.1, maximum: 10 }
            mean: { type: number, description: "The process mean, in the characteristic's unit." }
            cpk: { type: number, exclusiveMinimum: 0, description: "0 < Cpk ≤ Cp." }
          oneOf:
            - { required: [level], not: { required: [cp] } }
            - { required: [cp], not: { required: [level] } }
          not: { required: [mean, cpk] }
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
        label: { type: string, minLength: 1, pattern: "\\S", description: "Not blank." }
        kind:
          type: string
          enum: [part_tilt, thrust_tilt, part_offset, thrust_offset, part_mass, fin_cant, fin_tilt, impulse]
          description: "What the error does. Vector kinds (a magnitude at a uniform roll angle φ): part_tilt (parts turned about pivot_station_m, deg), thrust_tilt (the thrust axis tilted, eq. (1), deg), part_offset (parts moved off the axis, their mass only, mm; refused for a part of role nozzle), thrust_offset (the thrust line moved off the axis, parallel to it: the moment F·e, to first order a thrust tilt of e/l, l from the centre of gravity to the nozzle exit, mm). Scalar kinds: part_mass (kg or percent), fin_cant and fin_tilt (deg), impulse (percent)."
        parts: { type: array, items: { type: string } }
        part: { type: string }
        pivot_station_m: { type: number }
        nose_force: { type: boolean }
        fin: { type: integer, minimum: 0 }
        unit: { type: string, enum: [deg, mm, kg, percent] }
        lsl:
          type: number
          description: "Lower specification limit, in unit. Each limit lies within its kind's bound of the nominal (part_tilt 5 deg, thrust_tilt 5 deg, thrust_offset 5 mm, part_offset 20 mm, part_mass 50 % of the part's mass, fin_cant and fin_tilt 3 deg, impulse 20 %), else the design is refused (422, field design.characteristics[i].lsl or .usl); and when an evaluation, surface or goal is submitted the rocket must fly with this error alone at each limit in its scenario, else it is refused the same way, with the flight's reason."
        usl:
          type: number
          description: "Upper specification limit, in unit; the same rules as lsl."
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
          required: [speed_m_s, from_deg]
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
        rocket_id: { type: [integer, "null"], description: "A stored rocket; the reference rocket when absent. A mix with measured entries needs the sets' design." }
        scenario: { $ref: "#/components/schemas/Scenario" }
        mix:
          $ref: "#/components/schemas/RequestMix"
          description: "A quality per characteristic, or {\"measured\": set} to fly the Cp and mean the set's data show (the stored request and the result give the mix so resolved)."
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
              error_of_total: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "The same error (range, drift) as a share of the total variance with every input at its worst level: (linear − model)/total. How a term under 1 % of the variance is shown (its own relative error can be −96 % of almost nothing); 0 in checks stored before it was kept." }
        share_at_worst: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        model_kurtosis: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "Kurtosis E[(x − Ex)⁴]/Var² (3 for normal) of range and drift of the fourth-order model at the worst level: what sizes a fallback run. 0 in checks stored before it was kept." }
        falls_back: { type: boolean }
    FallbackTerm:
      type: object
      description: "A linear surface's Monte Carlo run for a term its check refused: sized up front to a stated precision from the check's kurtosis, and extended (same seed, more rockets) until the run's own 95 % intervals of its variances are that narrow."
      required: [role, model_kurtosis, stated_precision, planned_samples]
      properties:
        role: { type: string, pattern: "^(baseline|single:[a-z0-9_]+)$" }
        model_kurtosis: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "The check's kurtosis of the run's range and drift." }
        stated_precision: { type: number, description: "The 95 % interval of each of the run's variances lies within ± this (relative): 0.05." }
        planned_samples: { type: integer, description: "Rockets the run was sized to up front: 1.1·z²(κ − 1)/ln(1 + p)², rounded up to a thousand, from 1000 (or the request's samples) to 100 000." }
        samples: { type: integer, description: "Rockets the term was taken from, once the surface is fitted." }
        achieved_precision: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "The relative half-width the run's 95 % intervals of range and drift variance reached (the farther end of the squared Bonett interval)." }
        precision_met: { type: boolean, description: "Both within stated_precision; false only for a run at 100 000 rockets." }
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
        created_at: { type: string, format: date-time }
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
                    monte_carlo_terms: { type: array, items: { type: string }, description: "A linear surface's terms taken from Monte Carlo runs (its check found them not linear): characteristic names, and \"other dispersions\" for the baseline. Absent when none." }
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
                    fallback_terms: { type: array, items: { $ref: "#/components/schemas/FallbackTerm" }, description: "Each fallback run's stated and achieved precision, in the order of the runs (empty for surfaces stored before runs were sized)." }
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
      description: "paper: the ellipse on the half-widths of the two 95 % prediction intervals (pi·a·b; it holds fewer than 95 % of the rockets); ellipse95: the ellipse of the covariance's shape that holds 95 % of the rockets."
    SolveReason:
      type: string
      enum: [created, cost_table_changed, nightly, reoptimize, confirmation_missed]
    LevelMix:
      type: object
      description: Characteristic name to level name ("LQ (measured)" for a goal's measured process kept as measured).
      additionalProperties: { type: string }
    NamedMix:
      type: object
      required: [mix, cp, cost, area_m2]
      properties:
        mix: { $ref: "#/components/schemas/LevelMix" }
        cp: { type: object, additionalProperties: { type: number } }
        cost: { type: number }
        area_m2: { type: number }
    GoalRequest:
      type: object
      required: [cost_table_id]
      additionalProperties: false
      description: >
        Exactly one of target_area_m2, requirements and budget; conditions go with requirements or a
        budget (by default the goal's scenario, when it aims at a range), and confidence with
        target_area_m2 only.
      properties:
        name: { type: [string, "null"] }
        cost_table_id: { type: integer }
        target_area_m2: { type: number, exclusiveMinimum: 0, description: "The target on area_kind, m²." }
        requirements:
          type: array
          items: { $ref: "#/components/schemas/Requirement" }
          description: All must hold, each in every condition or in those it names.
        conditions:
          type: array
          maxItems: 12
          items: { $ref: "#/components/schemas/GoalCondition" }
          description: The scenarios of a sheet or a budget, each the goal's scenario aimed at its range; names unique.
        budget:
          type: object
          required: [per_rocket, minimize]
          additionalProperties: false
          properties:
            per_rocket: { type: number, exclusiveMinimum: 0, description: "Cost per rocket, in the cost table's currency." }
            minimize:
              $ref: "#/components/schemas/Requirement"
              description: "The measure whose worst condition is made best (a box's or a disk's probability is made largest). Only the kind and its shape are read, and max_fraction_of_range's presence, which measures sigma or PE per range."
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
        confirm_precision:
          type: [number, "null"]
          exclusiveMinimum: 0
          exclusiveMaximum: 1
          default: 0.062
          description: "An area goal's confirming run stops at the first check (100 rockets, then each a quarter more, on multiples of 50) whose 95 % interval of the paper's area has at most this half-width over the area: the control-variate interval where the run has one, else the plain one. `samples` is the most it flies; `null` flies them all. The default is the interval 1000 bivariate-normal rockets would give (exp(±1.96/√1000)). The verdict's `samples` says how many it took. For a 95 % ellipse goal (area_kind ellipse95) any number (the default) lets its run stop at the first check at which the controlled 95 % ellipse is as precise as all `samples` plain rockets would make it, and the verdict is judged on it. For a sheet goal any number (the default) lets its run stop at the first check at which each controlled PE, CEP and probability of the condition it flies is as precise as all `samples` plain rockets would make it (its interval no wider than the plain one times the root of the share flown), where every requirement there is such a statistic; `null` flies them all. Goals stored before this field fly all their samples."
        method: { $ref: "#/components/schemas/SurfaceMethod" }
        held:
          $ref: "#/components/schemas/QualityMix"
          description: "The quality of each characteristic the cost table does not price (held, not optimised). A characteristic neither priced nor held is refused."
        measured:
          type: object
          description: >
            Characteristics whose current process is measured, each `{"measured": set, "version"?,
            "level"}`: the process as measured takes the place of the cost table's level it names (at
            that level's price, named "<level> (measured)" in the answer), at the Cp its rms error
            has at its one-sided upper confidence bound (confidence c^(1/m) each, c the goal's, 0.95
            by default, m the measured characteristics); the table's other levels stay on offer.
            The goal keeps the version it read (the stored request names it). Fields
            measured.<name> and measured.<name>.level (422) when the set cannot be read or used, or
            the level is not one of the characteristic's in the table.
          propertyNames: { pattern: "^[a-z0-9_]{1,64}$" }
          additionalProperties:
            allOf:
              - { $ref: "#/components/schemas/MeasuredRef" }
              - { type: object, required: [level], properties: { level: { type: string, minLength: 1 } } }
    Requirement:
      type: object
      required: [kind]
      additionalProperties: false
      description: >
        One requirement as written. Areas (paper_area, ellipse95_area) take max in m²; sd_range,
        sd_deflection, pe_range and pe_deflection take max in m or max_fraction_of_range; cep takes
        max in m (about the mean point of impact); box takes length_m, width_m (whole, about the aim
        point), min_probability and an optional bias_m of the mean point; circle takes radius_m and
        min_probability. A field another kind needs is refused.
      properties:
        kind: { type: string, enum: [paper_area, ellipse95_area, sd_range, sd_deflection, pe_range, pe_deflection, cep, box, circle] }
        max: { type: number, exclusiveMinimum: 0 }
        max_fraction_of_range: { type: number, exclusiveMinimum: 0, description: "sigma or PE as a fraction of the condition's range (1/200 = 0.005)." }
        length_m: { type: number, exclusiveMinimum: 0 }
        width_m: { type: number, exclusiveMinimum: 0 }
        radius_m: { type: number, exclusiveMinimum: 0 }
        min_probability: { type: number, exclusiveMinimum: 0.5, exclusiveMaximum: 1 }
        bias_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "The mean point off the aim point (range, deflection), m; inside the box." }
        conditions: { type: array, items: { type: string }, description: "The conditions it holds in; all when absent." }
    GoalCondition:
      type: object
      required: [range_m]
      additionalProperties: false
      properties:
        name: { type: [string, "null"], minLength: 1, maxLength: 60, description: "By default the range in km (\"20 km\")." }
        range_m: { type: number, exclusiveMinimum: 0, description: "Within the rocket's reach in this scenario." }
        site_altitude_m: { type: [number, "null"], description: "Instead of the scenario's." }
        latitude_deg: { type: [number, "null"], minimum: -90, maximum: 90, description: "Instead of the scenario's." }
        propellant_temp_c: { type: [number, "null"], description: "The propellant's temperature, °C: the design's motor at it, by its motor.temperature coefficients (422 when the design gives none, or outside their qualified range)." }
    SheetCell:
      type: object
      required: [requirement, kind, condition, unit, limit, predicted, predicted_ci95, optimised_value, shape_factor, margin, ratio, binds]
      description: One requirement in one condition, by the surface's model of the impacts at the chosen mix.
      properties:
        requirement: { type: integer, description: "Its index in requirements." }
        kind: { type: string }
        condition: { type: string }
        unit: { type: string, enum: ["m", "m²", probability] }
        limit: { type: [number, "null"], description: "As written (m², m, or the least probability); null for a budget's measure." }
        predicted: { type: number, description: "The model's value (the probability inside, for a box or a disk)." }
        predicted_ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        optimised_value: { type: number, description: "The value the optimiser held to the limit: the normal formula at shape_factor." }
        shape_factor: { type: number }
        margin: { type: [number, "null"], description: "How far the predicted value is inside its limit (negative when past it)." }
        ratio: { type: number, description: "The optimised value over the limit (misses for probabilities); the largest binds." }
        binds: { type: boolean }
    SheetPoint:
      type: object
      required: [mix, cost, worst_ratio]
      properties:
        mix: { $ref: "#/components/schemas/LevelMix" }
        cost: { type: number }
        worst_ratio: { type: number }
    SheetAnswer:
      type: object
      required: [plan, feasible, mix, mix_cp, cost, currency, proved_optimal, confirm_condition]
      description: A sheet or a budget goal's answer.
      properties:
        plan: { type: string, enum: [requirements, budget] }
        feasible: { type: boolean, description: "Some mix meets the sheet (fits the budget); when not, mix is the nearest miss (the cheapest mix)." }
        mix: { $ref: "#/components/schemas/LevelMix" }
        mix_cp: { type: object, additionalProperties: { type: number } }
        mix_cpk: { type: object, additionalProperties: { type: number } }
        held: { $ref: "#/components/schemas/QualityMix" }
        cost: { type: number }
        currency: { type: string }
        proved_optimal: { type: boolean }
        confirm_condition: { type: string, description: "The condition the confirming run flies: the binding cell's." }
        sheet:
          type: object
          required: [feasible, mix, cost, cells, conditions, runner_up, proved_optimal, certificate, proof, settled]
          properties:
            feasible: { type: boolean }
            mix: { $ref: "#/components/schemas/LevelMix" }
            cost: { type: number }
            cells: { type: array, items: { $ref: "#/components/schemas/SheetCell" } }
            conditions:
              type: array
              items:
                type: object
                required: [name, range_m, range_sd_m, deflection_sd_m, paper_area_m2, ellipse95_area_m2]
                properties:
                  name: { type: string }
                  range_m: { type: number }
                  range_sd_m: { type: number }
                  deflection_sd_m: { type: number }
                  paper_area_m2: { type: number }
                  ellipse95_area_m2: { type: number }
            runner_up: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/SheetPoint" }] }
            proved_optimal: { type: boolean }
            certificate: { type: object }
            proof: { type: string, description: "What the proof covers." }
            settled: { type: boolean, description: "The shape factors settled at the chosen mix (else the problem was solved at the largest met)." }
            tradeoff:
              oneOf:
                - { type: "null" }
                - { type: array, items: { $ref: "#/components/schemas/SheetPoint" } }
        budget:
          type: object
          required: [budget, currency, best, cells, runner_up, proved_optimal, proof, more_budget, settled]
          properties:
            budget: { type: number }
            currency: { type: string }
            best: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/SheetPoint" }], description: "null when even the cheapest mix costs more." }
            cells: { type: array, items: { $ref: "#/components/schemas/SheetCell" } }
            runner_up: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/SheetPoint" }] }
            proved_optimal: { type: boolean }
            proof: { type: string }
            more_budget:
              type: array
              description: The best at 5 % and 10 % more budget.
              items:
                type: object
                required: [budget, best, worst_value]
                properties:
                  budget: { type: number }
                  best: { oneOf: [{ type: "null" }, { $ref: "#/components/schemas/SheetPoint" }] }
                  worst_value: { type: [number, "null"] }
            settled: { type: boolean }
    SheetVerdict:
      type: object
      required: [condition, samples, cells, meets, model_differs, impacts_pruned]
      description: The binding condition's requirements read off the confirming run's rockets.
      properties:
        condition: { type: string }
        samples: { type: integer, description: "The rockets the run flew: fewer than the goal's samples where it stopped once its controlled statistics were as precise as all of them would make them (see confirm_precision)." }
        cells:
          type: array
          items:
            type: object
            required: [requirement, kind, condition, unit, limit, flown, flown_ci95, meets, model, model_differs]
            properties:
              requirement: { type: integer }
              kind: { type: string }
              condition: { type: string }
              unit: { type: string }
              limit: { type: [number, "null"] }
              flown: { type: number, description: "sigma and areas from the run's summary; PE the median of |x - mean|; CEP the median distance from the mean point; a box's or a disk's share inside." }
              flown_ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
              controlled:
                type: object
                required: [value, ci95]
                description: >
                  The run's control-variate estimate of a PE, the CEP, a disk's or a box's probability:
                  the flown statistic less the same statistic of the same rockets' linear predictions,
                  plus that of 200 000 predictions of draws no rocket flew, with a 95 % interval from a
                  paired bootstrap (result.controlled_statistics). `meets` and `model_differs` are
                  judged on it. Absent for sigma and the areas, and for runs stored before it.
                properties:
                  value: { type: number }
                  ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
              meets: { type: [boolean, "null"], description: "The value meets the limit: the controlled one where there is one." }
              model: { type: number }
              model_differs: { type: boolean, description: "The model's value lies outside the run's interval (the controlled one where there is one)." }
        meets: { type: boolean }
        model_differs: { type: boolean }
        impacts_pruned: { type: boolean, description: "The retention policy dropped the impacts: only sigma and the areas are read." }
    Goal:
      type: object
      required: [id, name, created_at, state, request, cost_table_id, surface, versions, solution]
      properties:
        id: { type: integer }
        name: { type: string }
        created_at: { type: string, format: date-time }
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
        created_at: { type: string, format: date-time }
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
        result:
          oneOf:
            - { $ref: "#/components/schemas/Solution" }
            - { $ref: "#/components/schemas/SheetAnswer" }
        confirmation:
          type: object
          required: [state, evaluation_id, area_m2, confirmed]
          description: "The confirming Monte Carlo run of the chosen mix: at most the surface's samples, stopping at the goal's confirm_precision (the verdict's samples are the rockets it took); its seed, or confirm_seed."
          properties:
            state: { type: string, enum: [done, queued, running, failed, cancelled, not_submitted] }
            evaluation_id: { type: [integer, "null"] }
            area_m2: { type: [number, "null"] }
            confirmed: { type: [boolean, "null"], description: "Whether the run's area (of the goal's kind) meets the target; for a sheet, whether its binding condition's requirements all hold on the flown rockets." }
            sheet_verdict: { $ref: "#/components/schemas/SheetVerdict" }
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
                    controlled: { type: boolean, description: "Judged on the run's control-variate estimate of the paper's area (result.controlled), or of the 95 % ellipse's for an ellipse goal (result.controlled_statistics), whose interval is far narrower than the plain one; false for runs stored before them." }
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
            ellipse95_area_m2: { type: number, description: "The predicted 95 % ellipse: the ellipse of the predicted covariance that holds 95 % of the rockets the surface's model draws, pi·q·sqrt(det Sigma)." }
            ellipse95_area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
            ellipse95_radius2: { type: number, description: "Its squared Mahalanobis radius q by the surface's model of the impacts (5.99 were they normal)." }
            paper_area_share: { type: number, minimum: 0, maximum: 1, description: "The share of the rockets inside the paper's ellipse, by the same model." }
            ellipse95_share_ci95: { description: "The share the predicted 95 % ellipse holds were its area at either end of its interval.", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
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
        monte_carlo_terms: { type: array, items: { type: string }, description: "The terms of a linear surface that came from Monte Carlo runs (its check found them not linear); predicted and area_m2 are made with them. Absent when none." }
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
        created_at: { type: string, format: date-time }
        started_at: { type: [string, "null"], format: date-time }
        finished_at: { type: [string, "null"], format: date-time }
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
        area_m2: { type: number, description: "The paper's area: the ellipse on the two 95 % prediction intervals, pi·a·b with a and b their half-widths (pi/4 of the product of their widths). It holds fewer than 95 % of the rockets (area_share)." }
        area_ci95_m2: { description: "95 % confidence interval of area_m2 (delta method with the sample's fourth moments).", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        area_log_sd: { type: number, description: "Standard deviation of ln(area_m2): one-sided bounds are area·exp(±z·this)." }
        area_share: { type: number, minimum: 0, maximum: 1, description: "The share of this run's rockets inside the paper's ellipse." }
        area_share_ci95: { description: "Its 95 % (bootstrap) interval.", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        ellipse95_area_m2: { type: number, description: "The 95 % ellipse: the ellipse of the impacts' covariance shape that holds 95 % of the rockets, pi·q·sqrt(det S), q the empirical 0.95 quantile of the leave-one-out squared Mahalanobis distances." }
        ellipse95_area_ci95_m2: { description: "95 % interval of ellipse95_area_m2 (order statistics, Student's t).", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        ellipse95_log_sd: { type: number, description: "Standard deviation of ln(ellipse95_area_m2), from the spacing of the order statistics about its q." }
        ellipse95_log_sd_df: { type: number, description: "Its degrees of freedom: the area's bounds take Student's t with these (0, the normal quantile, before tolplan-stats-3)." }
        ellipse95_radius2: { type: number, description: "q, the ellipse's squared Mahalanobis radius (5.99 for normal impacts)." }
        ellipse95_share_ci95: { description: "95 % interval of the share of further rockets inside the 95 % ellipse.", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        statistics_version: { type: string, enum: [tolplan-stats-1, tolplan-stats-2, tolplan-stats-3], description: "The statistics that made these numbers; tolplan-stats-1 (normal theory) for results stored before tolplan-stats-2; tolplan-stats-3 takes the 95 % ellipse's area interval from its order statistics." }
    ControlledDispersion:
      type: object
      description: >
        The control-variate estimates of the run, beside the plain ones of `dispersion`: each
        rocket's linear prediction from its own draws (the design's derivatives, 4N + 1 flights) is
        the control, whose mean and covariance under the draws are known exactly, and the
        regression estimator takes the prediction's sampling error out of the flown spread
        (docs/statistics.md, "Control variates"). The impacts are the same rockets; only the
        estimates and their intervals differ. Absent in results stored before, and below 20 rockets.
      required: [n, control_used, rho, range_sd_m, range_sd_ci95_m, drift_sd_m, drift_sd_ci95_m, correlation, correlation_ci95, area_m2, area_ci95_m2, area_log_sd, area_variance_ratio, equivalent_samples]
      properties:
        n: { type: integer }
        control_used: { type: boolean, description: "False where the control would have widened the area's interval; then every number here is the plain one." }
        rho: { description: "The correlation of the flown range and drift with their linear predictions.", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        range_sd_m: { type: number }
        range_sd_ci95_m: { description: "95 % interval (delete-one jackknife of ln σ², Student's t with n − 6 degrees of freedom).", type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        drift_sd_m: { type: number }
        drift_sd_ci95_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        correlation: { type: number }
        correlation_ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        area_m2: { type: number, description: "The paper's area at the run's own prediction factor, from the controlled standard deviations." }
        area_ci95_m2: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        area_log_sd: { type: number, description: "Standard deviation of ln(area_m2)." }
        area_variance_ratio: { type: number, description: "Var(ln area) controlled over plain: the share of the plain run's sampling variance left." }
        equivalent_samples: { type: number, description: "The plain rockets that would give the same interval of the area: n over the ratio." }
    ControlledStatistic:
      type: object
      description: >
        One statistic of the run's impacts about their mean point, estimated with each rocket's
        linear prediction as the control: T(flown) − T(predicted, the same rockets) + T(predicted,
        200 000 draws no rocket flew), with a normal 95 % interval whose variance comes from 400
        paired bootstrap resamples of the rockets (docs/statistics.md, "Controlled PE, CEP and
        probabilities").
      required: [statistic, n, predictions, value, ci95, plain, control_used]
      properties:
        statistic: { type: string, enum: [pe_range, pe_deflection, cep, circle, box, ellipse95_area] }
        radius_m: { type: number, description: "A circle's radius." }
        half_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "A box's half-length in range and half-width in deflection." }
        bias_m: { type: array, items: { type: number }, minItems: 2, maxItems: 2, description: "A box's stated offset of the mean point." }
        n: { type: integer, description: "The flown rockets." }
        predictions: { type: integer, description: "The predictions of draws no rocket flew." }
        value: { type: number }
        ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 }
        plain: { type: object, required: [value, ci95], properties: { value: { type: number }, ci95: { type: array, items: { type: number }, minItems: 2, maxItems: 2 } } }
        control_used: { type: boolean, description: "False where the controlled interval would have been wider than the plain one; then value and ci95 are the plain ones." }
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
        created_at: { type: string, format: date-time }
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
                controlled: { $ref: "#/components/schemas/ControlledDispersion" }
                controlled_statistics:
                  type: array
                  description: >
                    The control-variate estimates of the impact statistics the run was asked for: a
                    requirement sheet's confirming run states its PEs, CEP, disks and boxes so.
                    Absent for other runs.
                  items: { $ref: "#/components/schemas/ControlledStatistic" }
            - { type: "null" }
        impacts:
          oneOf:
            - { type: array, items: { $ref: "#/components/schemas/Impact" } }
            - { type: "null" }
        impacts_pruned_at:
          type: string
          format: date-time
          description: >
            When the retention policy dropped the impacts (then `impacts` is null, the answer is not
            final, and the CSV answers 410); absent while they are stored. A resubmission of the
            same request flies them again and removes it.
