$schema: "http://json-schema.org/draft-07/schema#"
title: stt workflow configuration
description: >
  One config drives every artifact. Unknown keys are refused; missing optional
  keys take the defaults below. Per-axis quantities are lists, one entry per output.
type: object
additionalProperties: false
required: [task, system, controller, synthesis, simulation]
definitions:
  positive: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  vector: {type: array, items: {type: number}, minItems: 1}
  posvector: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
  nonnegvector: {type: array, items: {type: number, minimum: 0}, minItems: 1}
  box:
    type: object
    additionalProperties: false
    required: [lower, upper]
    properties:
      lower: {$ref: "#/definitions/vector"}
      upper: {$ref: "#/definitions/vector"}
  obstacle:
    type: object
    additionalProperties: false
    required: [name]
    properties:
      name: {type: string, minLength: 1}
      lower: {$ref: "#/definitions/vector"}
      upper: {$ref: "#/definitions/vector"}
      A: {type: array, items: {$ref: "#/definitions/vector"}, minItems: 1}
      b: {$ref: "#/definitions/vector"}
    oneOf:
      - required: [lower, upper]
      - required: [A, b]
properties:
  run:
    description: results/<run>/ holds this run's outputs; a plain name (no '.', '..' or separators).
    type: string
    pattern: "^[A-Za-z0-9_-][A-Za-z0-9_.-]*$"
    default: paper
  methods:
    description: Tube methods to build; the names allowed are the registered ones (stt.methods).
    type: array
    items: {type: string}
    minItems: 1
    uniqueItems: true
    default: [proposed, das]
  reference:
    description: The paper's published numbers (tube control points and effort table).
    type: string
    default: reference/paper_published.json
  task:
    type: object
    additionalProperties: false
    required: [t_c, start_set, target_set]
    properties:
      t_c: {$ref: "#/definitions/positive"}
      start_set: {$ref: "#/definitions/box"}
      target_set: {$ref: "#/definitions/box"}
      y0: {$ref: "#/definitions/vector"}
      workspace: {$ref: "#/definitions/box"}
      obstacles:
        type: array
        items: {$ref: "#/definitions/obstacle"}
        default: []
  system:
    type: object
    additionalProperties: false
    required: [f_up, g_up, g_low, d_up]
    properties:
      model:
        description: The plant the PPC drives (stt.systems); its bounds are checked against f_up, g_up, g_low.
        type: string
        enum: [omnidirectional, single_integrator, omnidirectional_acceleration]
        default: omnidirectional
      u3:
        description: Yaw rate (rad/s) of the omnidirectional robot, constant over the run.
        type: number
        default: 0.0
      f_up: {$ref: "#/definitions/nonnegvector"}
      g_up: {$ref: "#/definitions/posvector"}
      g_low: {$ref: "#/definitions/posvector"}
      d_up: {$ref: "#/definitions/nonnegvector"}
      p2: {$ref: "#/definitions/nonnegvector"}
  controller:
    type: object
    additionalProperties: false
    required: [K, u_max]
    properties:
      K: {$ref: "#/definitions/posvector"}
      u_max: {$ref: "#/definitions/posvector"}
      stages:
        description: >-
          Stages 2..N of the backstepping cascade (stt.backstepping) for an N-th order model;
          K and u_max above are stage 1's (u_max bounds the virtual control u_1 for N >= 2).
          Each stage has its gain, its limit (the last stage's is the actuator's) and its
          funnel phi(t) = (p - q) exp(-mu t) + q.
        type: array
        items:
          type: object
          additionalProperties: false
          required: [K, u_max, p, q, mu]
          properties:
            K: {$ref: "#/definitions/posvector"}
            u_max: {$ref: "#/definitions/posvector"}
            p: {$ref: "#/definitions/posvector"}
            q: {$ref: "#/definitions/posvector"}
            mu: {$ref: "#/definitions/nonnegvector"}
  synthesis:
    type: object
    additionalProperties: false
    default: {}
    properties:
      proposed:
        type: object
        additionalProperties: false
        default: {}
        properties:
          degree: {type: integer, minimum: 1, maximum: 30, default: 7}
          w_min: {type: number, exclusiveMinimum: 0, default: 0.4}
          delta: {type: number, exclusiveMinimum: 0, default: 0.01}
          k: {type: number, exclusiveMinimum: 0, default: 20.0}
          d_safe: {type: number, minimum: 0, default: 0.1}
          sample_dt: {type: number, exclusiveMinimum: 0, default: 0.05}
          alpha_mode: {type: string, enum: [paper, conservative], default: paper}
          ipopt:
            type: object
            additionalProperties: false
            default: {}
            properties:
              max_iter: {type: integer, minimum: 1, default: 3000}
              tol: {type: number, exclusiveMinimum: 0, default: 1.0e-8}
      das:
        type: object
        additionalProperties: false
        default: {}
        properties:
          degree: {type: integer, minimum: 1, maximum: 15, default: 5}
          sample_dt: {type: number, exclusiveMinimum: 0, default: 0.5}
          eta_min: {type: number, minimum: 0, default: 0.4}
          eta_max: {type: number, exclusiveMinimum: 0, default: 0.8}
          seed: {type: integer, minimum: 0, default: 0}
          timeout_s: {type: number, exclusiveMinimum: 0, default: 120}
  simulation:
    type: object
    additionalProperties: false
    required: [initial_state]
    properties:
      dt: {type: number, exclusiveMinimum: 0, default: 0.001}
      control_period: {type: number, exclusiveMinimum: 0, default: 0.03}
      initial_state: {$ref: "#/definitions/vector"}
      disturbance:
        type: object
        additionalProperties: false
        default: {model: none}
        properties:
          model: {type: string, enum: [none, constant, sinusoid, random, outward], default: none}
          value: {$ref: "#/definitions/vector"}
          amplitude: {$ref: "#/definitions/vector"}
          frequency_hz: {type: number, minimum: 0}
          phase: {type: number}
          bound: {$ref: "#/definitions/nonnegvector"}
          seed: {type: integer, minimum: 0}
          hold_s: {type: number, exclusiveMinimum: 0}
        # Defaults of the keys a model reads, filled in only for that model.
        allOf:
          - if: {properties: {model: {const: sinusoid}}}
            then: {properties: {frequency_hz: {default: 0.5}, phase: {default: 0.0}}}
          - if: {properties: {model: {const: random}}}
            then: {properties: {seed: {default: 0}, hold_s: {default: 0.1}}}
  robustness:
    description: Monte Carlo over bounded disturbances for the saturated controller.
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_monte_carlo: {type: integer, minimum: 1, default: 200}
      seed: {type: integer, minimum: 0, default: 0}
      alpha_modes:
        type: array
        items: {type: string, enum: [paper, conservative]}
        default: [paper, conservative]
  sweep:
    description: >
      A parameter sweep (config/sweeps/*.yaml, given with --configfile). When present,
      `rule all` builds results/sweeps/<name>/ instead of the paper artifacts. Keys are
      dotted paths into this config (controller.u_max, task.obstacles[0].upper); the
      grid is the product of the `parameters` lists (stt.sweep).
    type: object
    additionalProperties: false
    required: [name, parameters]
    properties:
      name:
        description: results/sweeps/<name>/ holds this sweep's outputs.
        type: string
        pattern: "^[A-Za-z0-9_.-]+$"
      parameters:
        description: dotted key -> list of values; a number given for a per-axis key is broadcast to every axis.
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*(\\.[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*)*$"}
        additionalProperties: {type: array, minItems: 1}
      set:
        description: dotted key -> value applied to every point before the parameters.
        type: object
        propertyNames: {pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*(\\.[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*)*$"}
        default: {}
      follow:
        description: dotted key -> dotted key whose absolute value (per axis) it takes, applied last (system.d_up follows a disturbance bound).
        type: object
        propertyNames: {pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*(\\.[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*)*$"}
        additionalProperties: {type: string, pattern: "^[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*(\\.[A-Za-z_][A-Za-z0-9_]*(\\[[0-9]+\\])*)*$"}
        default: {}
      methods:
        description: "Methods run at every point (default: the top-level methods)."
        type: array
        items: {type: string}
        minItems: 1
        uniqueItems: true
      batch_size:
        description: Points per job; a job builds each solver once and reuses it for its points.
        type: integer
        minimum: 1
        default: 8
      frontier:
        description: >
          Feasibility frontier of the proposed synthesis along one parameter (infeasible
          below, feasible above): the smallest feasible grid value, refined by bisection.
        type: object
        additionalProperties: false
        required: [parameter]
        properties:
          parameter: {type: string}
          lower:
            description: Lower end of the bisection bracket when no grid value is infeasible.
            type: number
            exclusiveMinimum: 0
            default: 0.05
          tol: {type: number, exclusiveMinimum: 0, default: 1.0e-3}
      plot:
        type: object
        additionalProperties: false
        properties:
          x: {type: string}
          ys: {type: array, items: {type: string}, minItems: 1}
          hue: {type: string}
          title: {type: string}
  claim_robustness:
    description: >
      The Das et al. baseline over degree x sample step x Z3 seed against the paper run's
      proposed tube (results/<run>/claim_robustness.csv): does the effort claim depend on
      which feasible tube Z3 picks?
    type: object
    additionalProperties: false
    default: {}
    properties:
      degrees:
        type: array
        items: {type: integer, minimum: 1, maximum: 15}
        minItems: 1
        uniqueItems: true
        default: [3, 4, 5]
      sample_dts:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0.25, 0.4, 0.5]
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2, 3, 4]
