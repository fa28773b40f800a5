// The JSON Schema of tuning files (tune.schema.json), for editors and CI: the same keys and forms
// load_tune accepts. What a schema cannot know (key paths against the base scenario's plugins,
// metrics against its summary) load_tune checks with located errors.
#include "study/tune.hpp"

namespace hevsim::study {

namespace {

const char* const kTuneSchema = R"json({
  "$schema": "https://json-schema.org/draft/2020-12/schema",
  "$id": "tune.schema.json",
  "title": "hevsim tuning file (format 1, docs/tuning.md)",
  "type": "object",
  "required": ["hevsim_tune", "base", "parameters"],
  "additionalProperties": false,
  "properties": {
    "hevsim_tune": {"const": 1, "description": "Format version."},
    "name": {"type": "string"},
    "description": {"type": "string"},
    "base": {"type": "string", "description": "The base scenario, relative to this file."},
    "training": {"$ref": "#/$defs/case_set", "description": "The cases the objective is computed on (default: the base scenario alone)."},
    "held_out": {"$ref": "#/$defs/case_set", "description": "Cases reported at the result, never tuned on."},
    "parameters": {
      "type": "array", "minItems": 1, "maxItems": 32,
      "items": {
        "type": "object", "required": ["key", "min", "max"], "additionalProperties": false,
        "properties": {
          "key": {"type": "string", "description": "Scenario key path of a numeric parameter, e.g. strategy.soc_high_pct."},
          "min": {"type": "number"},
          "max": {"type": "number"},
          "start": {"type": "number", "description": "Start of the local pass without a global one (default: the base's value)."},
          "integer": {"type": "boolean"},
          "scale": {"enum": ["linear", "log"]}
        }
      }
    },
    "objective": {
      "description": "A summary metric, or one the tuner derives (soc_corrected_fuel_kwh, soc_corrected_fuel_wh_per_km).",
      "anyOf": [
        {"type": "string"},
        {"type": "object", "required": ["metric"], "additionalProperties": false,
         "properties": {"metric": {"type": "string"}, "reduce": {"enum": ["mean", "sum"]}}}
      ]
    },
    "correction_efficiency": {"type": "number", "exclusiveMinimum": 0, "maximum": 1,
      "description": "Fuel-to-stored-energy efficiency of the derived SOC-corrected metrics (required by them)."},
    "constraints": {
      "type": "array", "maxItems": 64,
      "items": {
        "anyOf": [
          {"type": "string", "pattern": "^\\s*\\S+\\s+(>=|<=)\\s+(baseline(\\s*[+-]\\s*[-+0-9.eE]+)?|[-+0-9.eE]+)\\s*$"},
          {"type": "object", "required": ["metric"], "additionalProperties": false,
           "properties": {"metric": {"type": "string"}, "min": {"type": "number"}, "max": {"type": "number"},
                          "relative_to": {"const": "baseline"}}}
        ]
      }
    },
    "report": {"type": "array", "maxItems": 64, "items": {"type": "string"},
      "description": "Metrics reported per case beside the objective, not optimised."},
    "reference": {"$ref": "#/$defs/strategy_section", "description": "The strategy the reference (DP) runs with."},
    "baseline": {"$ref": "#/$defs/strategy_section", "description": "The strategy the baseline runs with (default: the base's own)."},
    "algorithm": {
      "type": "object", "additionalProperties": false,
      "properties": {
        "global": {"enum": ["GN_DIRECT_L", "GN_CRS2_LM", "none"]},
        "local": {"enum": ["auto", "LN_BOBYQA", "LN_COBYLA", "LN_SBPLX", "none"]},
        "global_evaluations": {"type": "integer", "minimum": 0, "maximum": 100000},
        "local_evaluations": {"type": "integer", "minimum": 0, "maximum": 100000},
        "time_s": {"type": "number", "minimum": 0},
        "seed": {"type": "integer", "minimum": 0, "maximum": 4294967295},
        "penalty": {"type": "number", "minimum": 0}
      }
    }
  },
  "$defs": {
    "case_set": {
      "type": "object", "additionalProperties": false,
      "properties": {
        "base": {"type": "string"},
        "matrix": {"type": "string", "description": "A matrix file whose cases these are (alone)."},
        "axes": {"type": "object", "additionalProperties": {"type": "array"}},
        "zip": {"type": "array", "items": {"type": "array", "items": {"type": "string"}}},
        "exclude": {"type": "array", "items": {"type": "object"}},
        "cases": {"type": "array", "items": {"type": "object"}}
      }
    },
    "strategy_section": {
      "type": "object", "required": ["strategy"], "additionalProperties": false,
      "properties": {"strategy": {"$ref": "scenario.schema.json#/$defs/strategy"}}
    }
  }
}
)json";

}  // namespace

const char* tune_schema_text() { return kTuneSchema; }

}  // namespace hevsim::study
