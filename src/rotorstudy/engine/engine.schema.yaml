# JSON schema (draft 2020-12, written as YAML) of an engine description file.
# Semantic checks that a schema cannot express (node references, duplicate
# nodes, connectivity, inner diameter below outer) are in rotorstudy.engine.model.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: rotorstudy engine
type: object
additionalProperties: false
required: [name, spools, components]
$defs:
  source:
    description: where the numbers of this entry come from; one string for all, or a string per key
    oneOf:
      - type: string
        minLength: 1
      - type: object
        additionalProperties: {type: string, minLength: 1}
  positive: {type: number, exclusiveMinimum: 0}
  nonnegative: {type: number, minimum: 0}
  node: {type: integer, minimum: 1}
  coefficients:
    anyOf:
      - {type: number}
      - {type: array, minItems: 1, items: {type: number}}
  material:
    type: object
    additionalProperties: false
    properties:
      E: {$ref: "#/$defs/positive"}
      nu: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 0.5}
      rho: {$ref: "#/$defs/positive"}
      source: {$ref: "#/$defs/source"}
  element:
    type: object
    additionalProperties: false
    required: [length, od, id, source]
    properties:
      length: {$ref: "#/$defs/positive"}
      od: {$ref: "#/$defs/positive"}
      id: {$ref: "#/$defs/nonnegative"}
      E: {$ref: "#/$defs/positive"}
      nu: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 0.5}
      rho: {$ref: "#/$defs/positive"}
      source: {$ref: "#/$defs/source"}
properties:
  name: {type: string}
  description: {type: string}
  gravity:
    type: object
    additionalProperties: false
    required: [g, source]
    properties:
      g: {$ref: "#/$defs/nonnegative"}
      direction:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
      source: {$ref: "#/$defs/source"}
  spools:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [speed_ratio, source]
      properties:
        speed_ratio: {type: number}
        description: {type: string}
        source: {$ref: "#/$defs/source"}
  components:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [name, nodes, elements, material]
      properties:
        name: {type: string}
        description: {type: string}
        spool: {type: string}
        z0: {type: number}
        z0_source: {type: string}
        nodes:
          type: array
          items: {$ref: "#/$defs/node"}
          minItems: 2
        material: {$ref: "#/$defs/material"}
        rayleigh:
          type: object
          additionalProperties: false
          required: [alpha, beta, source]
          properties:
            alpha: {$ref: "#/$defs/nonnegative"}
            beta: {$ref: "#/$defs/nonnegative"}
            source: {$ref: "#/$defs/source"}
        elements:
          type: array
          items: {$ref: "#/$defs/element"}
          minItems: 1
  disks:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [node, mass, Id, Ip, source]
      properties:
        node: {$ref: "#/$defs/node"}
        mass: {$ref: "#/$defs/positive"}
        Id: {$ref: "#/$defs/nonnegative"}
        Ip: {$ref: "#/$defs/nonnegative"}
        source: {$ref: "#/$defs/source"}
  point_masses:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [node, name, mass, source]
      properties:
        node: {$ref: "#/$defs/node"}
        name: {type: string}
        mass: {$ref: "#/$defs/positive"}
        z: {type: number}
        source: {$ref: "#/$defs/source"}
  springs:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [name, nodes, kx, ky, source]
      properties:
        name: {type: string}
        nodes:
          type: array
          minItems: 2
          maxItems: 2
          items:
            oneOf:
              - {$ref: "#/$defs/node"}
              - {const: ground}
        kx: {$ref: "#/$defs/nonnegative"}
        ky: {$ref: "#/$defs/nonnegative"}
        cx: {$ref: "#/$defs/nonnegative"}
        cy: {$ref: "#/$defs/nonnegative"}
        source: {$ref: "#/$defs/source"}
  # bearings, sfds, rubs, linear_bearings: one section per link kind, its entry schema in
  # rotorstudy/forces/kinds/<kind>.py (ENTRY_SCHEMA), added by rotorstudy.engine.model
  calibration:
    type: object
    additionalProperties: false
    required: [source, factors]
    properties:
      source: {type: string}
      targets_hz:
        type: array
        items: {$ref: "#/$defs/positive"}
      critical_speeds:
        type: object
        additionalProperties: false
        required: [case, rpm_range, targets]
        properties:
          source: {type: string}
          case: {type: object}
          rpm_range:
            type: array
            items: {$ref: "#/$defs/positive"}
            minItems: 2
            maxItems: 2
          targets:
            type: array
            minItems: 1
            items:
              type: object
              additionalProperties: false
              required: [node, spool, rpm]
              properties:
                node: {type: integer, minimum: 1}
                spool: {type: string}
                rpm: {$ref: "#/$defs/positive"}
                source: {type: string}
      tolerances:
        type: object
        additionalProperties: false
        properties:
          frequency: {type: number, exclusiveMinimum: 0, maximum: 1}
          critical_speed: {type: number, exclusiveMinimum: 0, maximum: 1}
      factors:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [value, keys]
          properties:
            value: {$ref: "#/$defs/positive"}
            components:
              type: array
              items: {type: string}
            elements:
              type: array
              items: {type: integer, minimum: 0}
            springs:
              type: array
              items: {type: string}
            point_masses:
              type: array
              items: {type: string}
            keys:
              type: array
              items: {enum: [od, id, length, kx, ky, cx, cy, mass]}
              minItems: 1
            bounds:
              type: array
              items: {$ref: "#/$defs/positive"}
              minItems: 2
              maxItems: 2
