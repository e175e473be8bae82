# JSON schema (draft 2020-12) of config/config.yaml; checked before any job runs.
# The case keys inside `defaults` and `case` are checked again by rotorstudy's case schema.
$schema: "https://json-schema.org/draft/2020-12/schema"
type: object
additionalProperties: false
required: [engine, support_groups, defaults, sweep, studies]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  case: {type: object}
  spring_set:
    type: object
    additionalProperties: {type: number, exclusiveMinimum: 0}
  sweep_override:
    type: object
    additionalProperties: false
    properties:
      rpm_start: {$ref: "#/$defs/positive"}
      rpm_stop: {$ref: "#/$defs/positive"}
      rpm_step: {$ref: "#/$defs/positive"}
      chunk_size: {type: integer, minimum: 1, maximum: 1000}
      first_max_transient_revolutions: {type: number, minimum: 0, maximum: 1.0e6}
      direction: {enum: [up, down, both]}
      chunk_start: {enum: [chained, static]}
properties:
  engine: {type: string}
  # where the study writes, relative to the working directory (default: results/ for the paper's
  # config alone, results/<name of the last config file>/ for any other or merged config)
  results: {type: string, pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*$"}
  paper:
    description: >
      draw the outputs that compare with the paper (Table 3, Fig 7, the critical speeds, regimes_vs_paper.md);
      false for another engine's study. Default true.
    type: boolean
  allow_implausible:
    description: >
      case keys (as the messages name them, e.g. studies.my_study.case.bearing_clearance) whose value
      is meant although it lies outside the physical range rotorstudy.study.plausible gives
    type: array
    items: {type: string}
  support_groups:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/$defs/spring_set"}
  defaults: {$ref: "#/$defs/case"}
  sweep:
    type: object
    additionalProperties: false
    required: [rpm_start, rpm_stop, rpm_step, chunk_size, first_max_transient_revolutions]
    properties:
      rpm_start: {$ref: "#/$defs/positive"}
      rpm_stop: {$ref: "#/$defs/positive"}
      rpm_step: {$ref: "#/$defs/positive"}
      chunk_size: {type: integer, minimum: 1, maximum: 1000}
      first_max_transient_revolutions: {type: number, minimum: 0, maximum: 1.0e6}
      direction: {enum: [up, down, both]}
      chunk_start:
        description: >
          chained (default): each chunk after the first of a direction starts from the final state
          of the chunk before it, so the chunks follow one branch as one run-up does; static: every
          chunk starts from the static equilibrium (chunks run in parallel; a first speed inside a
          band of coexisting responses may land on another branch)
        enum: [chained, static]
      classification:
        type: object
        additionalProperties: false
        properties:
          rel_tol: {type: number, exclusiveMinimum: 0, maximum: 1}
          floor_rel: {type: number, exclusiveMinimum: 0, maximum: 1}
          k_chaos: {type: number, exclusiveMinimum: 0, maximum: 1}
          samples_per_revolution: {type: integer, minimum: 1}
  studies:
    type: object
    minProperties: 1
    # a study's name becomes a path (results/sweeps/<name>/...): letters, digits, _ . - only
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [description, figures]
      properties:
        description: {type: string}
        group: {type: string}
        case: {$ref: "#/$defs/case"}
        sweep: {$ref: "#/$defs/sweep_override"}
        figures:
          type: object
          propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_-]*$"}
          additionalProperties:
            type: object
            additionalProperties: false
            required: [node, spool]
            properties:
              node: {type: integer, minimum: 1}
              spool: {type: string}
              section: {enum: [common, own]}
  maps:
    type: object
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [description, parameter, variants, node, spool]
      properties:
        description: {type: string}
        parameter:
          type: object
          additionalProperties: false
          required: [key, values, label]
          properties:
            key: {type: string, pattern: "^[a-z_]+(\\.[a-z_]+)*$"}
            values: {type: array, items: {type: number}, minItems: 1}
            label: {type: string}
        variants:
          type: object
          minProperties: 1
          additionalProperties:
            type: object
            additionalProperties: false
            properties:
              group: {type: string}
              case: {$ref: "#/$defs/case"}
        sweep: {$ref: "#/$defs/sweep_override"}
        node: {type: integer, minimum: 1}
        spool: {type: string}
  orbits:
    description: >
      periodic orbits by shooting along the speed grid of these studies (`snakemake -j2 branches`),
      every rpm_step rpm (a multiple of the study's step), stability changes located to locate_tol_rpm;
      method natural (the orbit at each grid speed, each from the last) or arclength
      (pseudo-arclength from the first speed over the grid's range: passes folds, follows unstable parts)
    type: object
    additionalProperties: false
    required: [studies, rpm_step]
    properties:
      studies:
        description: >
          the studies by name, each with its own options or none: rpm_step (else orbits.rpm_step),
          steps_per_revolution of the shot flow (else the study's) and extra_rpm, speeds of the
          sweep's grid added
        type: object
        minProperties: 1
        additionalProperties:
          type: [object, "null"]
          additionalProperties: false
          properties:
            rpm_step: {$ref: "#/$defs/positive"}
            steps_per_revolution: {type: integer, minimum: 16, maximum: 65536}
            extra_rpm: {type: array, items: {$ref: "#/$defs/positive"}}
      rpm_step: {$ref: "#/$defs/positive"}
      locate_tol_rpm: {type: number, exclusiveMinimum: 0, maximum: 10000}
      method: {enum: [natural, arclength]}
  vc:
    type: object
    additionalProperties: false
    required: [rpm, figures]
    properties:
      rpm: {$ref: "#/$defs/positive"}
      group: {type: string}
      case: {$ref: "#/$defs/case"}
      figures:
        type: object
        propertyNames: {enum: [fig08, fig09]}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [nodes, rotor]
          properties:
            nodes: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
            rotor: {type: string}
  conclusions:
    description: >
      the paper's conclusions as criteria on this study's results (rotorstudy.conclusions): the claims
      file, and which study of this config plays each role the criteria name
    type: object
    additionalProperties: false
    required: [claims, roles]
    properties:
      claims: {type: string}
      roles:
        type: object
        propertyNames:
          enum: [norub_stiff_small, norub_stiff_large, norub_soft_small, linrub_high, linrub_low, nlrub_r15_small,
                 nlrub_r10_small, nlrub_r15_large, nlrub_r10_large]
        additionalProperties: {type: string}
  convergence:
    description: >
      `snakemake -j2 convergence`: every `every`-th speed of each study's first branch rerun at `factor` times
      its steps per revolution from the state it started from in the study (rotorstudy.study.convergence)
    type: object
    additionalProperties: false
    properties:
      every: {type: integer, minimum: 1}
      factor: {type: integer, minimum: 2, maximum: 16}
  ensemble:
    description: >
      `snakemake -j2 ensemble`: every member of the ensemble file (and the engine file itself, member
      `default`) runs the conclusions' studies on a coarser grid and the SFD study, then the ensemble's tables
    type: object
    additionalProperties: false
    required: [members, sweep]
    properties:
      members: {type: string}
      sfd_speeds:
        description: the SFD cases' evaluation speeds per member (default [resonance]; the conclusions read that one)
        type: array
        items: {enum: [resonance, paper]}
        minItems: 1
        uniqueItems: true
        contains: {const: resonance}
      results: {type: string, pattern: "^[A-Za-z0-9_][A-Za-z0-9_.-]*(/[A-Za-z0-9_][A-Za-z0-9_.-]*)*$"}
      sweep:
        type: object
        additionalProperties: false
        required: [rpm_step]
        properties:
          rpm_step: {$ref: "#/$defs/positive"}
  sfd:
    type: object
    additionalProperties: false
    required: [targets, steps]
    properties:
      group: {type: string}
      case: {$ref: "#/$defs/case"}
      targets:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [node, spool, paper_rpm, search_rpm, search_step_rpm, table, figure]
          properties:
            node: {type: integer, minimum: 1}
            spool: {type: string}
            paper_rpm: {$ref: "#/$defs/positive"}
            search_rpm:
              type: array
              items: {$ref: "#/$defs/positive"}
              minItems: 2
              maxItems: 2
            search_step_rpm: {$ref: "#/$defs/positive"}
            table: {enum: [table6, table7]}
            figure: {enum: [fig12, fig13]}
      steps:
        type: object
        propertyNames: {pattern: "^[a-z]$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [key, values, fixed]
          properties:
            key: {enum: [clearance, mu, length, radius]}
            values: {type: array, items: {$ref: "#/$defs/positive"}, minItems: 1}
            fixed:
              type: object
              additionalProperties: false
              properties:
                clearance: {$ref: "#/$defs/positive"}
                mu: {$ref: "#/$defs/positive"}
                length: {$ref: "#/$defs/positive"}
                radius: {$ref: "#/$defs/positive"}
