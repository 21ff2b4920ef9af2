# JSON schema (draft 7, in YAML) of a study config: configs/*.yaml merged with `--config`.
# Checked by pipelines/common.smk (snakemake.utils.validate) before anything else, so a bad key
# fails at once with one line naming it (pipelines/config_check.py formats the message). Scheme
# and kernel names are checked there too, against `arena list` (no list of names here).
# A new config key must be added here: unknown keys are errors (they are usually typos).
$schema: "http://json-schema.org/draft-07/schema#"
description: SPH Arena study config
type: object
additionalProperties: false
definitions:
  names:
    description: '"available" (every scheme of `arena list`) or a list of names'
    oneOf:
      - {type: string, enum: [available, all]}
      - {type: array, items: {type: string}, minItems: 1}
  positive_int: {type: integer, minimum: 1}
  label_list: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
  scan:
    type: object
    additionalProperties: false
    required: [parameter, values]
    properties:
      parameter: {type: string, pattern: "^[A-Za-z][A-Za-z0-9_]*([.][A-Za-z0-9_]+)+$"}
      values: {type: array, minItems: 1}
      tests: {type: [array, "null"], items: {enum: [sedov, gresho, sod, evrard]}}
      schemes: {anyOf: [{$ref: "#/definitions/names"}, {type: "null"}]}
      kernels: {type: [array, "null"], items: {type: string}}
      n: {anyOf: [{$ref: "#/definitions/label_list"}, {type: "null"}]}
properties:
  study: {type: [string, integer], pattern: "^[A-Za-z0-9_.-]+$"}
  schemes: {$ref: "#/definitions/names"}
  kernels: {type: array, items: {type: string}, minItems: 1}
  eta: {type: number, exclusiveMinimum: 0}
  threads: {$ref: "#/definitions/positive_int"}
  threads_by_n:
    description: "label side -> threads, e.g. {64: 16, 128: 64} (pipelines/resources.smk)"
    type: [object, "null"]
    additionalProperties: {$ref: "#/definitions/positive_int"}
  cost_calibration: {type: [string, "null"], description: "the cost model's calibration file"}
  tests:
    type: [object, "null"]
    additionalProperties: false
    patternProperties:
      "^(sedov|gresho|sod|evrard)$":
        type: [object, "null"]
        additionalProperties: false
        required: [n]
        properties:
          n: {$ref: "#/definitions/label_list"}
          fiducial: {type: [integer, "null"], minimum: 1}
  glass:
    type: object
    additionalProperties: false
    properties:
      mode: {enum: [fast, faithful]}
      damping_crossings: {type: [number, "null"], minimum: 0}
      end_crossings: {type: [number, "null"], exclusiveMinimum: 0}
      jitter: {type: number, minimum: 0}
      seed: {type: integer, minimum: 0}
      scheme: {type: [string, "null"]}
      tile:
        description: "sizes built by tiling a base glass (ics glass-tile), or null"
        type: [object, "null"]
        additionalProperties: false
        required: [sizes, base, relax_crossings]
        properties:
          sizes: {$ref: "#/definitions/label_list"}
          base: {$ref: "#/definitions/positive_int"}
          relax_crossings: {type: number, exclusiveMinimum: 0}
  evrard_reference:
    type: object
    additionalProperties: false
    properties:
      shells: {$ref: "#/definitions/positive_int"}
  score:
    type: object
    additionalProperties: false
    properties:
      sod_variant: {enum: [exact, script]}
      gresho_radius: {enum: [cylindrical, spherical]}
  report:
    type: object
    additionalProperties: false
    properties:
      title: {type: [string, number]}
      muted: {type: [array, "null"], items: {type: string}}
  engine:
    type: object
    additionalProperties: false
    properties:
      build: {type: [boolean, string]}
      binary: {type: string, minLength: 1}
      stamp: {enum: [sources, hash, version]}
  scheme_dir: {type: string, minLength: 1}
  scan:
    # a list of scans; a single scan may be given as a mapping instead of a one-entry list
    type: [array, object, "null"]
    items: {$ref: "#/definitions/scan"}
    if: {type: object}
    then: {$ref: "#/definitions/scan"}
  stress:
    type: [object, "null"]
    additionalProperties: false
    properties:
      scenes: {type: [array, "null"], items: {type: string, pattern: "^[a-z0-9-]+$"}}
      schemes: {anyOf: [{$ref: "#/definitions/names"}, {type: "null"}]}
      kernels: {type: [array, "null"], items: {type: string}}
      kernels_by_scheme:
        type: [object, "null"]
        additionalProperties: {type: array, items: {type: string}}
      scene_dir: {type: string}
      jitter: {type: number, minimum: 0}
      seed: {type: integer, minimum: 0}
      timeout: {type: number, exclusiveMinimum: 0}
      nice: {type: [integer, "null"], minimum: -20, maximum: 19}
      threads: {type: [integer, "null"], minimum: 1}
