openapi: 3.1.0
info:
  title: tolplan
  version: 0.1.0
  description: >
    Tolerance-allocation service for rocket manufacturing. The HTTP API arrives with the planning
    service (issue 4); until then the flight core is reached through the `tolplan` command line.
paths: {}
