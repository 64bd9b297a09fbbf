#include "model/ModelDocs.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "model/ParameterTable.hpp"
#include "model/Plausibility.hpp"
#include "physics/Units.hpp"

namespace hemoloop::model {

using ojson = nlohmann::ordered_json;

namespace {

// The schema's structure that the tables do not describe. A node {"@table": NAME, ...} becomes the
// object of table NAME (its other keys follow; "@properties" replaces generated properties);
// {"@boundary": true} the boundary's one-of over its types; "@quantities" the quantity names.
const char* const kSkeleton = R"json(
{
 "$schema": "https://json-schema.org/draft/2020-12/schema",
 "title": "hemoloop model file",
 "type": "object",
 "description": "A hemoloop model file (format version 1). Numbers are in the units of the units block (default m and Pa), converted to SI on load; keys ending in _s are always seconds, blood.* is always SI. Keys starting with '_' are comments everywhere; any other unknown key is an error. Cross-references (vessel ids, attachments of every vessel end, connectivity, heart timing, table monotonicity, probe x within length) are checked by the loader, not by this schema.",
 "properties": {
  "hemoloop_model": {
   "type": "integer",
   "const": 1,
   "description": "Format version: 1."
  },
  "name": {
   "$ref": "#/$defs/text",
   "description": "Model name (default: the file's stem)."
  },
  "description": {
   "$ref": "#/$defs/text",
   "description": "Free text describing the model."
  },
  "metadata": {
   "description": "Free-form (sources, notes; an object by convention); copied into summary.json. The loader accepts any JSON value."
  },
  "units": {
   "type": "object",
   "description": "Units of every dimensional number except blood.* and keys ending in _s. Derived: flow length^3/s, volume length^3, R pressure*s/length^3, L pressure*s^2/length^3, C length^3/pressure, E pressure/length^3, B pressure*s^2/length^6, wave speed length/s.",
   "properties": {
    "length": {
     "enum": [
      "m",
      "cm",
      "mm"
     ],
     "description": "Length unit (default m)."
    },
    "pressure": {
     "enum": [
      "Pa",
      "kPa",
      "mmHg",
      "dyn/cm2"
     ],
     "description": "Pressure unit (default Pa); mmHg = 133.322 Pa."
    }
   },
   "patternProperties": {
    "^_": {
     "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
    }
   },
   "additionalProperties": false
  },
  "plausibility": {
   "type": "object",
   "description": "A model that leaves the plausible ranges of the human circulation says why: 'off' silences the warnings, 'ranges' widens named ranges ([low, high] in SI). Absurd values (beyond 1e6 times the table's range) stay errors. See docs/model-format.md, 'Checks'.",
   "properties": {
    "reason": {
     "type": "string",
     "minLength": 1,
     "description": "Why this model leaves the human ranges (required)."
    },
    "off": {
     "type": "boolean",
     "description": "No plausibility warnings for this model."
    },
    "ranges": {
     "type": "object",
     "description": "Widened ranges, [low, high] in the table's SI unit.",
     "propertyNames": {
      "enum": "@quantities"
     },
     "additionalProperties": {
      "type": "array",
      "items": {
       "type": "number"
      },
      "minItems": 2,
      "maxItems": 2
     }
    }
   },
   "required": [
    "reason"
   ],
   "patternProperties": {
    "^_": {
     "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
    }
   },
   "additionalProperties": false
  },
  "blood": {
   "@table": "blood"
  },
  "numerics": {
   "@table": "numerics"
  },
  "run": {
   "@table": "run"
  },
  "vessels": {
   "type": "array",
   "minItems": 1,
   "items": {
    "$ref": "#/$defs/vessel"
   },
   "description": "The 1D vessels (at least one)."
  },
  "boundaries": {
   "type": "array",
   "items": {
    "$ref": "#/$defs/boundary"
   },
   "description": "Conditions closing single vessel ends."
  },
  "junctions": {
   "type": "array",
   "items": {
    "$ref": "#/$defs/junction"
   },
   "description": "Vessel ends meeting."
  },
  "beds": {
   "type": "array",
   "items": {
    "$ref": "#/$defs/bed"
   },
   "description": "Microvascular beds joining an artery outlet to a vein inlet."
  },
  "heart": {
   "$ref": "#/$defs/heart",
   "description": "The four-chamber heart and pulmonary circulation."
  },
  "stenoses": {
   "type": "array",
   "items": {
    "$ref": "#/$defs/stenosis"
   },
   "description": "Stenoses (Young & Tsai 1973): each narrows one vessel at a position; the loader splits that vessel there into the segment before (keeping its id) and '<id>_distal' after, joined by the stenosis' pressure drop. One per vessel."
  },
  "metabolism": {
   "type": "array",
   "minItems": 1,
   "maxItems": 1,
   "description": "Dalla Man 2007's glucose-insulin model on the beds (docs/model-format.md, 'Metabolism'; docs/metabolism.md). Declares the solutes glucose (mg/dL) and insulin (pmol/L, plasma).",
   "items": {
    "type": "object",
    "required": ["organs"],
    "properties": {
     "id": {"type": "string"},
     "model": {"enum": ["dalla_man_2007"]},
     "subject": {"enum": ["normal", "type2_diabetes"], "description": "whose published parameters are the defaults"},
     "body_weight_kg": {"type": "number", "minimum": 20, "maximum": 300},
     "hematocrit": {"type": "number", "minimum": 0.1, "maximum": 0.7},
     "liver_insulin_uptake": {"type": "number", "minimum": 0.5, "exclusiveMaximum": 1, "description": "fraction of the insulin reaching the liver taken into its hepatocyte pool"},
     "interstitial_exchange_min": {"type": "number", "minimum": 0.05, "maximum": 60},
     "basal_phase_min": {"type": "number", "minimum": 0, "maximum": 1440, "description": "long-time transport before t = 0 of the test"},
     "duration_min": {"type": "number", "exclusiveMinimum": 1, "maximum": 2880},
     "transport_dx_cm": {"type": "number", "minimum": 0, "maximum": 100, "description": "the transport's cell size unless --transport-dx says otherwise (default 5; 0: the flow grid)"},
     "parameters": {"type": "object", "additionalProperties": {"type": "number"}, "description": "Dalla Man's parameters by name (docs/metabolism.md lists them with units and the published values)"},
     "organs": {
      "type": "object",
      "properties": {
       "gut": {"type": "array", "items": {"type": "string"}},
       "pancreas": {"type": "array", "items": {"type": "string"}},
       "portal": {"type": "array", "items": {"type": "string"}},
       "liver_arterial": {"type": "array", "items": {"type": "string"}},
       "liver_portal": {"type": "array", "items": {"type": "string"}},
       "brain": {"type": "array", "items": {"type": "string"}},
       "kidneys": {"type": "array", "items": {"type": "string"}},
       "insulin_dependent": {"type": "array", "items": {"type": "string"}}
      },
      "additionalProperties": false
     },
     "meals": {
      "type": "array",
      "items": {
       "type": "object",
       "properties": {
        "t_min": {"type": "number", "minimum": 0},
        "carbohydrate_g": {"type": "number", "minimum": 0, "maximum": 1000},
        "carbohydrate_g_per_kg": {"type": "number", "minimum": 0, "maximum": 10}
       },
       "additionalProperties": false
      }
     }
    },
    "patternProperties": {"^_": {}},
    "additionalProperties": false
   }
  },
  "solutes": {
   "type": "array",
   "description": "Solutes carried by the transport (docs/model-format.md, 'Solutes'; docs/transport.md).",
   "items": {
    "type": "object",
    "properties": {
     "id": {
      "type": "string",
      "pattern": "^(?!\\.$)[^/]+$",
      "description": "Names the solute's group in results.h5 (solutes/<id>): no '/', not '.'."
     },
     "unit": {
      "type": "string",
      "description": "<amount>/<volume> (volume L, dL, mL, m3) or a unit without a volume (s, 1)."
     },
     "initial": {
      "type": "number",
      "minimum": 0,
      "description": "Uniform initial concentration (default 0)."
     },
     "diffusivity_m2_s": {
      "type": "number",
      "minimum": 0,
      "maximum": 0.001
     },
     "volumetric_source": {
      "type": "number",
      "minimum": 0,
      "description": "Concentration units per second in every control volume (blood age: 1)."
     },
     "sources": {
      "type": "array",
      "items": {
       "type": "object",
       "properties": {
        "site": {
         "$ref": "#/$defs/solute_site"
        },
        "rate": {
         "type": "number",
         "minimum": 0,
         "description": "amount/s"
        },
        "start_s": {
         "type": "number",
         "minimum": 0
        },
        "duration_s": {
         "type": "number",
         "exclusiveMinimum": 0
        },
        "rate_table": {
         "type": "object",
         "description": "amount/s piecewise linear through (t_s, values), zero outside the table's span; instead of rate, start_s and duration_s",
         "properties": {
          "t_s": {
           "type": "array",
           "items": {
            "type": "number",
            "minimum": 0
           },
           "minItems": 2
          },
          "values": {
           "type": "array",
           "items": {
            "type": "number",
            "minimum": 0
           },
           "minItems": 2
          }
         },
         "required": [
          "t_s",
          "values"
         ],
         "additionalProperties": false
        }
       },
       "required": [
        "site"
       ],
       "oneOf": [
        {
         "properties": {
          "rate": true
         },
         "required": [
          "rate"
         ],
         "not": {
          "properties": {
           "rate_table": true
          },
          "required": [
           "rate_table"
          ]
         }
        },
        {
         "properties": {
          "rate_table": true
         },
         "required": [
          "rate_table"
         ],
         "not": {
          "anyOf": [
           {
            "properties": {
             "rate": true
            },
            "required": [
             "rate"
            ]
           },
           {
            "properties": {
             "start_s": true
            },
            "required": [
             "start_s"
            ]
           },
           {
            "properties": {
             "duration_s": true
            },
            "required": [
             "duration_s"
            ]
           }
          ]
         }
        }
       ],
       "patternProperties": {
        "^_": {}
       },
       "additionalProperties": false
      }
     },
     "clearances": {
      "type": "array",
      "items": {
       "type": "object",
       "properties": {
        "site": {
         "$ref": "#/$defs/solute_site"
        },
        "k_per_s": {
         "type": "number",
         "minimum": 0
        },
        "extraction_fraction": {
         "type": "number",
         "minimum": 0,
         "exclusiveMaximum": 1,
         "description": "Instead of k_per_s (one of the two): the well-stirred extraction of the site's through-flow."
        }
       },
       "required": [
        "site"
       ],
       "patternProperties": {
        "^_": {}
       },
       "additionalProperties": false
      }
     },
     "fixed": {
      "type": "array",
      "items": {
       "type": "object",
       "properties": {
        "site": {
         "$ref": "#/$defs/solute_site"
        },
        "c": {
         "type": "number",
         "minimum": 0
        }
       },
       "required": [
        "site",
        "c"
       ],
       "patternProperties": {
        "^_": {}
       },
       "additionalProperties": false
      }
     }
    },
    "required": [
     "id",
     "unit"
    ],
    "patternProperties": {
     "^_": {}
    },
    "additionalProperties": false
   }
  },
  "probes": {
   "type": "array",
   "items": {
    "$ref": "#/$defs/probe"
   },
   "description": "Sampling points for probes.csv."
  },
  "clinical_sites": {
   "type": "object",
   "description": "Where summary.json's clinical measures are read: each named site is a vessel and one of its recorded sites.",
   "properties": {
    "brachial": {
     "$ref": "#/$defs/clinical_site"
    },
    "radial": {
     "$ref": "#/$defs/clinical_site"
    },
    "carotid": {
     "$ref": "#/$defs/clinical_site"
    },
    "femoral": {
     "$ref": "#/$defs/clinical_site"
    },
    "supraceliac_aorta": {
     "$ref": "#/$defs/clinical_site"
    },
    "infrarenal_aorta": {
     "$ref": "#/$defs/clinical_site"
    },
    "portal_vein": {
     "$ref": "#/$defs/clinical_site"
    },
    "hepatic_vein": {
     "$ref": "#/$defs/clinical_site"
    }
   },
   "patternProperties": {
    "^_": {}
   },
   "additionalProperties": false
  },
  "layout": {
   "type": "object",
   "description": "Free-form 2D schematic coordinates for the report's body map (vessels: id -> polyline [[x, y], ...] inlet to outlet; beds: id -> [x, y]; heart: [x, y]), in arbitrary schematic units, y down."
  }
 },
 "patternProperties": {
  "^_": {
   "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
  }
 },
 "additionalProperties": false,
 "required": [
  "vessels"
 ],
 "if": {
  "properties": {
   "heart": true
  },
  "required": [
   "heart"
  ]
 },
 "then": {
  "required": [
   "run"
  ],
  "properties": {
   "run": {
    "type": "object",
    "properties": {
     "period_s": true
    },
    "required": [
     "period_s"
    ]
   }
  }
 },
 "$defs": {
  "clinical_site": {
   "type": "object",
   "properties": {
    "vessel": {
     "$ref": "#/$defs/id",
     "description": "The vessel's id."
    },
    "site": {
     "enum": [
      "inlet",
      "midpoint",
      "outlet"
     ],
     "description": "Which recorded site (default midpoint)."
    }
   },
   "required": [
    "vessel"
   ],
   "patternProperties": {
    "^_": {}
   },
   "additionalProperties": false
  },
  "solute_site": {
   "type": "object",
   "description": "A well-mixed place: exactly one of vessel (with position 0-1), bed (with compartment), chamber, pulmonary.",
   "properties": {
    "vessel": {
     "type": "string"
    },
    "position": {
     "type": "number",
     "minimum": 0,
     "maximum": 1
    },
    "bed": {
     "type": "string"
    },
    "compartment": {
     "enum": [
      "arterioles",
      "capillaries",
      "venules"
     ]
    },
    "chamber": {
     "enum": [
      "ra",
      "rv",
      "la",
      "lv"
     ]
    },
    "pulmonary": {
     "type": "string"
    }
   },
   "patternProperties": {
    "^_": {}
   },
   "additionalProperties": false
  },
  "id": {
   "description": "An id: a string, or an integer (converted to its decimal string).",
   "anyOf": [
    {
     "type": "string"
    },
    {
     "type": "integer"
    }
   ]
  },
  "text": {
   "description": "Text: a string (the loader also accepts an integer and converts it).",
   "anyOf": [
    {
     "type": "string"
    },
    {
     "type": "integer"
    }
   ]
  },
  "waveform": {
   "type": "object",
   "description": "A time signal: exactly one of constant, table, fourier, gaussian. Values are in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit); times in s.",
   "properties": {
    "constant": {
     "type": "number",
     "description": "Constant value in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit)."
    },
    "table": {
     "type": "object",
     "description": "Piecewise-linear table. t_s and values must have the same length (>= 2) and t_s must increase strictly (checked by the loader, not by this schema).",
     "properties": {
      "t_s": {
       "type": "array",
       "minItems": 2,
       "items": {
        "type": "number"
       },
       "description": "Sample times [s, always SI]."
      },
      "values": {
       "type": "array",
       "minItems": 2,
       "items": {
        "type": "number"
       },
       "description": "Sample values in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit)."
      },
      "periodic": {
       "type": "boolean",
       "description": "Repeat the table with period = its time span (default false)."
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "t_s",
      "values"
     ]
    },
    "fourier": {
     "type": "object",
     "description": "v(t) = scale*[a0 + sum_n amplitude_n*sin(2*pi*n*t/period_s + phase_rad_n)].",
     "properties": {
      "period_s": {
       "type": "number",
       "description": "Period T [s, always SI]. Must be > 0.",
       "exclusiveMinimum": 0
      },
      "a0": {
       "type": "number",
       "description": "Mean term a0 in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit)."
      },
      "harmonics": {
       "type": "array",
       "description": "Harmonics n = 1, 2, ... in order.",
       "items": {
        "type": "object",
        "description": "One harmonic.",
        "properties": {
         "amplitude": {
          "type": "number",
          "description": "Amplitude a_n in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit)."
         },
         "phase_rad": {
          "type": "number",
          "description": "Phase phi_n [rad]."
         }
        },
        "patternProperties": {
         "^_": {
          "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
         }
        },
        "additionalProperties": false,
        "required": [
         "amplitude",
         "phase_rad"
        ]
       }
      },
      "scale": {
       "type": "number",
       "description": "Factor multiplying the whole series [dimensionless] (default 1)."
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "period_s",
      "a0",
      "harmonics"
     ]
    },
    "gaussian": {
     "type": "object",
     "description": "peak*exp(-((t - t0_s)/tau_s)^2).",
     "properties": {
      "peak": {
       "type": "number",
       "description": "Peak value in the unit of the quantity the waveform gives (flow: length^3/s; pressure: the pressure unit)."
      },
      "t0_s": {
       "type": "number",
       "description": "Time of the peak [s, always SI]."
      },
      "tau_s": {
       "type": "number",
       "description": "Width tau [s, always SI]. Must be > 0.",
       "exclusiveMinimum": 0
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "peak",
      "t0_s",
      "tau_s"
     ]
    }
   },
   "patternProperties": {
    "^_": {
     "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
    }
   },
   "additionalProperties": false,
   "oneOf": [
    {
     "properties": {
      "constant": true
     },
     "required": [
      "constant"
     ]
    },
    {
     "properties": {
      "table": true
     },
     "required": [
      "table"
     ]
    },
    {
     "properties": {
      "fourier": true
     },
     "required": [
      "fourier"
     ]
    },
    {
     "properties": {
      "gaussian": true
     },
     "required": [
      "gaussian"
     ]
    }
   ]
  },
  "vessel": {
   "@table": "vessel",
   "allOf": [
    {
     "oneOf": [
      {
       "properties": {
        "radius": true
       },
       "required": [
        "radius"
       ],
       "not": {
        "anyOf": [
         {
          "properties": {
           "radius_in": true
          },
          "required": [
           "radius_in"
          ]
         },
         {
          "properties": {
           "radius_out": true
          },
          "required": [
           "radius_out"
          ]
         }
        ]
       }
      },
      {
       "properties": {
        "radius_in": true,
        "radius_out": true
       },
       "required": [
        "radius_in",
        "radius_out"
       ],
       "not": {
        "properties": {
         "radius": true
        },
        "required": [
         "radius"
        ]
       }
      }
     ]
    },
    {
     "oneOf": [
      {
       "properties": {
        "wave_speed": true
       },
       "required": [
        "wave_speed"
       ],
       "not": {
        "anyOf": [
         {
          "properties": {
           "young_modulus": true
          },
          "required": [
           "young_modulus"
          ]
         },
         {
          "properties": {
           "wall_thickness": true
          },
          "required": [
           "wall_thickness"
          ]
         }
        ]
       }
      },
      {
       "properties": {
        "young_modulus": true,
        "wall_thickness": true
       },
       "required": [
        "young_modulus",
        "wall_thickness"
       ],
       "not": {
        "properties": {
         "wave_speed": true
        },
        "required": [
         "wave_speed"
        ]
       }
      }
     ]
    }
   ]
  },
  "boundary": {
   "@boundary": true
  },
  "junction": {
   "type": "object",
   "description": "Vessel ends meeting at a point: 2 to 4 ends in all, at least one outlet and one inlet.",
   "properties": {
    "id": {
     "$ref": "#/$defs/id",
     "description": "Junction id (string or integer)."
    },
    "outlets": {
     "type": "array",
     "minItems": 1,
     "maxItems": 3,
     "items": {
      "$ref": "#/$defs/id"
     },
     "description": "Ids of vessels meeting the junction with their outlet (blood enters the junction)."
    },
    "inlets": {
     "type": "array",
     "minItems": 1,
     "maxItems": 3,
     "items": {
      "$ref": "#/$defs/id"
     },
     "description": "Ids of vessels meeting the junction with their inlet (blood leaves the junction)."
    }
   },
   "patternProperties": {
    "^_": {
     "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
    }
   },
   "additionalProperties": false,
   "required": [
    "id",
    "outlets",
    "inlets"
   ],
   "allOf": [
    {
     "if": {
      "properties": {
       "outlets": {
        "type": "array",
        "minItems": 3
       }
      },
      "required": [
       "outlets"
      ]
     },
     "then": {
      "properties": {
       "inlets": {
        "type": "array",
        "maxItems": 1
       }
      }
     }
    },
    {
     "if": {
      "properties": {
       "outlets": {
        "type": "array",
        "minItems": 2
       }
      },
      "required": [
       "outlets"
      ]
     },
     "then": {
      "properties": {
       "inlets": {
        "type": "array",
        "maxItems": 2
       }
      }
     }
    }
   ]
  },
  "bed": {
   "@table": "bed"
  },
  "heart": {
   "@table": "heart",
   "@properties": {
    "venae_cavae": {
     "type": "array",
     "minItems": 1,
     "items": {
      "type": "string"
     },
     "description": "Ids (strings only here) of the vessels whose outlets drain into the right atrium."
    },
    "activation": {
     "@table": "heart_activation"
    },
    "chambers": {
     "type": "object",
     "description": "The four chambers.",
     "properties": {
      "ra": {
       "$ref": "#/$defs/chamber"
      },
      "rv": {
       "$ref": "#/$defs/chamber"
      },
      "la": {
       "$ref": "#/$defs/chamber"
      },
      "lv": {
       "$ref": "#/$defs/chamber"
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "ra",
      "rv",
      "la",
      "lv"
     ]
    },
    "valves": {
     "type": "object",
     "description": "The four valves.",
     "properties": {
      "tricuspid": {
       "$ref": "#/$defs/valve"
      },
      "pulmonary": {
       "$ref": "#/$defs/valve"
      },
      "mitral": {
       "$ref": "#/$defs/valve"
      },
      "aortic": {
       "$ref": "#/$defs/valve"
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "tricuspid",
      "pulmonary",
      "mitral",
      "aortic"
     ]
    },
    "pulmonary": {
     "type": "object",
     "description": "Pulmonary circulation: compliant compartments joined by links; the pulmonary valve feeds the first compartment.",
     "properties": {
      "compartments": {
       "type": "array",
       "minItems": 1,
       "description": "Compliant compartments, the first fed by the pulmonary valve.",
       "items": {
        "$ref": "#/$defs/pulmonary_compartment"
       }
      },
      "links": {
       "type": "array",
       "minItems": 1,
       "description": "Links between compartments; at least one must have \"to\": \"la\" (checked by the loader).",
       "items": {
        "$ref": "#/$defs/pulmonary_link"
       }
      }
     },
     "patternProperties": {
      "^_": {
       "description": "Comment: keys starting with '_' are ignored by the loader (any value)."
      }
     },
     "additionalProperties": false,
     "required": [
      "compartments",
      "links"
     ]
    }
   }
  },
  "stenosis": {
   "@table": "stenosis"
  },
  "probe": {
   "@table": "probe",
   "oneOf": [
    {
     "properties": {
      "x": true
     },
     "required": [
      "x"
     ],
     "not": {
      "properties": {
       "x_rel": true
      },
      "required": [
       "x_rel"
      ]
     }
    },
    {
     "properties": {
      "x_rel": true
     },
     "required": [
      "x_rel"
     ],
     "not": {
      "properties": {
       "x": true
      },
      "required": [
       "x"
      ]
     }
    }
   ]
  },
  "bed_compartment": {
   "@table": "bed_compartment"
  },
  "chamber": {
   "@table": "chamber"
  },
  "valve": {
   "@table": "valve"
  },
  "pulmonary_compartment": {
   "@table": "pulmonary_compartment"
  },
  "pulmonary_link": {
   "@table": "pulmonary_link"
  }
 }
})json";

const char* const kComment = "Comment: keys starting with '_' are ignored by the loader (any value).";

std::string fmtNumber(double x) { return fmt::format("{:g}", x); }

std::string unitDoc(UnitKind k) { return unitKindInfo(k).docName; }

/// "Length [length unit of the units block: m, cm or mm] (default 0.001 m). Must be > 0."
std::string schemaDescription(const Parameter& p) {
  std::string s = p.description;
  if (p.type == ParamType::Number) s += fmt::format(" [{}]", unitDoc(p.unit));
  if (p.type == ParamType::Integer) s += " [count]";
  if (p.defaultValue) {
    const char* si = unitKindInfo(p.unit).siUnit;
    s += fmt::format(" (default {}{}{})", fmtNumber(*p.defaultValue), *si ? " " : "", si);
  } else if (*p.defaultText)
    s += fmt::format(" (default: {})", p.defaultText);
  if (p.need == Need::Alternative) s += "; one of a group (see the element's description)";
  if (p.type == ParamType::Number && !(std::isinf(p.bounds.lo) && std::isinf(p.bounds.hi)))
    s += ". Must be " + p.bounds.text();
  return s + ".";
}

ojson schemaProperty(const Parameter& p) {
  ojson j;
  switch (p.type) {
    case ParamType::Number:
      j["type"] = "number";
      break;
    case ParamType::Integer:
      j["type"] = "integer";
      j["minimum"] = int(p.bounds.lo);
      j["maximum"] = int(p.bounds.hi);
      break;
    case ParamType::Boolean:
      j["type"] = "boolean";
      break;
    case ParamType::Enum:
      j["enum"] = ojson::array();
      for (const char* o : p.options) j["enum"].push_back(o);
      break;
    case ParamType::Id:
      j["$ref"] = "#/$defs/id";
      break;
    case ParamType::Text:
      j["$ref"] = "#/$defs/text";
      break;
    case ParamType::Other:
      if (*p.schemaRef) j["$ref"] = std::string("#/$defs/") + p.schemaRef;
      break;
  }
  j["description"] = schemaDescription(p);
  if (p.type == ParamType::Number) {
    if (std::isfinite(p.bounds.lo)) j[p.bounds.loOpen ? "exclusiveMinimum" : "minimum"] = p.bounds.lo;
    if (std::isfinite(p.bounds.hi)) j[p.bounds.hiOpen ? "exclusiveMaximum" : "maximum"] = p.bounds.hi;
  }
  return j;
}

ojson expand(const ojson& node);

/// The object of one table: its parameters (those of `only`, if given), comments allowed, nothing else.
ojson tableObject(const ElementKind& k, const ojson& replaced, const std::vector<std::string>& only = {}) {
  ojson o;
  o["type"] = "object";
  o["description"] = k.description;
  o["properties"] = ojson::object();
  ojson required = ojson::array();
  for (const Parameter& p : k.parameters) {
    if (!only.empty() && std::find(only.begin(), only.end(), p.key) == only.end()) continue;
    o["properties"][p.key] = replaced.contains(p.key) ? expand(replaced[p.key]) : schemaProperty(p);
    if (p.need == Need::Required) required.push_back(p.key);
  }
  o["patternProperties"] = {{"^_", {{"description", kComment}}}};
  o["additionalProperties"] = false;
  if (!required.empty()) o["required"] = required;
  return o;
}

/// A boundary is one of its types, each allowing the common keys and its own.
ojson boundarySchema() {
  const ElementKind& b = elementKind("boundary");
  struct TypeKeys {
    const char* type;
    const char* what;
    std::vector<std::string> keys;
    const char* table;
  };
  const std::vector<TypeKeys> types = {
      {"flow", "prescribed flow", {"vessel", "end", "flow", "conservative"}, nullptr},
      {"pressure", "prescribed pressure", {"vessel", "end", "pressure"}, nullptr},
      {"non_reflecting", "incoming Riemann invariant held at rest", {"vessel", "end"}, nullptr},
      {"closed", "Q = 0, conservative", {"vessel", "end"}, nullptr},
      {"windkessel3", "three-element RCR Windkessel", {"vessel", "end"}, "windkessel3"},
  };
  ojson o;
  o["type"] = "object";
  o["description"] = b.description;
  o["required"] = {"vessel", "end", "type"};
  o["properties"] = {{"type", schemaProperty(b["type"])}};
  o["oneOf"] = ojson::array();
  for (const auto& t : types) {
    ojson branch = tableObject(b, ojson::object(), t.keys);
    branch["description"] = fmt::format("Boundary of type {}: {}.", t.type, t.what);
    ojson props = ojson::object();
    ojson required = {"vessel", "end", "type"};
    for (const auto& [key, value] : branch["properties"].items()) {
      props[key] = value;
      if (key == "end") props["type"] = {{"const", t.type}, {"description", std::string(t.what) + "."}};
    }
    if (std::string(t.type) == "flow") required.push_back("flow");
    if (std::string(t.type) == "pressure") required.push_back("pressure");
    if (t.table) {
      const ElementKind& w = elementKind(t.table);
      for (const Parameter& p : w.parameters) {
        props[p.key] = schemaProperty(p);
        if (p.need == Need::Required) required.push_back(p.key);
      }
    }
    branch["properties"] = props;
    branch["required"] = required;
    o["oneOf"].push_back(branch);
  }
  return o;
}

ojson expand(const ojson& node) {
  if (node.is_object()) {
    if (node.contains("@boundary")) return boundarySchema();
    if (node.contains("@table")) {
      const ElementKind& k = elementKind(node["@table"].get<std::string>());
      ojson o = tableObject(k, node.value("@properties", ojson::object()));
      for (const auto& [key, value] : node.items())
        if (key[0] != '@') o[key] = expand(value);
      return o;
    }
    ojson o = ojson::object();
    for (const auto& [key, value] : node.items()) o[key] = expand(value);
    return o;
  }
  if (node.is_array()) {
    ojson a = ojson::array();
    for (const auto& v : node) a.push_back(expand(v));
    return a;
  }
  if (node.is_string() && node.get<std::string>() == "@quantities") {
    ojson a = ojson::array();
    for (const auto& q : quantityRanges()) a.push_back(q.name);
    return a;
  }
  return node;
}

// --- docs/model-format.md ------------------------------------------------------------------

/// "pressure*s/length^3", "s", "—".
std::string unitColumn(const Parameter& p) {
  switch (p.type) {
    case ParamType::Number: {
      if (p.unit == UnitKind::None) return "—";
      std::string s = unitKindInfo(p.unit).pattern;
      for (auto [from, to] : {std::pair{"{L}", "length"}, std::pair{"{P}", "pressure"}})
        for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from))
          s.replace(at, std::string(from).size(), to);
      return "`" + s + "`";
    }
    case ParamType::Integer:
      return "integer";
    case ParamType::Boolean:
      return "`true`/`false`";
    case ParamType::Enum: {
      std::string s;
      for (const char* o : p.options) s += (s.empty() ? "" : ", ") + fmt::format("`{}`", o);
      return s;
    }
    case ParamType::Id:
      return "id";
    case ParamType::Text:
      return "text";
    case ParamType::Other:
      return *p.schemaRef ? std::string(p.schemaRef) : "structure (below)";
  }
  return "";
}

std::string defaultColumn(const Parameter& p) {
  if (p.need == Need::Required) return "required";
  std::string s;
  if (p.defaultValue) {
    const char* si = unitKindInfo(p.unit).siUnit;
    s = fmtNumber(*p.defaultValue) + (*si ? std::string(" ") + si : "");
  } else if (*p.defaultText)
    s = p.defaultText;
  if (p.need == Need::Alternative) return s.empty() ? "one of a group" : "one of a group; " + s;
  return s.empty() ? "—" : s;
}

std::string acceptedColumn(const Parameter& p) {
  if (p.type == ParamType::Number) return p.bounds.text();
  if (p.type == ParamType::Integer) return fmt::format("[{:g}, {:g}]", p.bounds.lo, p.bounds.hi);
  return "";
}

std::string escapeCell(std::string s) {
  for (std::size_t at = s.find('|'); at != std::string::npos; at = s.find('|', at + 2)) s.replace(at, 1, "\\|");
  return s;
}

std::string parameterTable(const ElementKind& k) {
  std::string s = fmt::format("`{}`: {}\n\n", k.path, escapeCell(k.description));
  s += "| key | unit | default | accepted | plausible (Checks) | meaning |\n|---|---|---|---|---|---|\n";
  for (const Parameter& p : k.parameters)
    s += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", p.key, unitColumn(p), escapeCell(defaultColumn(p)),
                     acceptedColumn(p), p.quantity ? fmt::format("`{}`", p.quantity) : "", escapeCell(p.description));
  return s;
}

std::string quantityTable() {
  std::string s =
      "| quantity | what | low (SI) | high (SI) | SI unit | with `cm` + `mmHg` | keys | source |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& q : quantityRanges()) {
    const double scale = std::pow(1e-2, q.lengthPower) * std::pow(physics::kPaPerMmHg, q.pressurePower);
    std::string keys;
    for (const auto& k : elementKinds()) {
      std::string mine;
      for (const auto& p : k.parameters)
        if (p.quantity && std::string(p.quantity) == q.name)
          mine += (mine.empty() ? "" : ", ") + fmt::format("`{}`", p.key);
      if (!mine.empty()) keys += (keys.empty() ? "" : "; ") + std::string(k.name) + ": " + mine;
    }
    if (*quantityOtherUses(q.name)) keys += (keys.empty() ? "" : "; ") + std::string(quantityOtherUses(q.name));
    s += fmt::format("| `{}` | {} | {:g} | {:g} | {} | {:g} – {:g} {} | {} | {} |\n", q.name, q.description, q.lo, q.hi,
                     q.siUnit, q.lo / scale, q.hi / scale, unitText(unitKindOf(q), "cm", "mmHg"), keys,
                     escapeCell(q.source));
  }
  return s;
}

}  // namespace

ojson modelSchema() { return expand(ojson::parse(kSkeleton)); }

std::string modelSchemaText() { return modelSchema().dump(2, ' ', false) + "\n"; }

std::string regenerateModelFormat(const std::string& md) {
  const std::string open = "<!-- generated: ", close = "<!-- end generated: ";
  std::string out;
  std::size_t at = 0;
  while (true) {
    const std::size_t start = md.find(open, at);
    if (start == std::string::npos) break;
    const std::size_t nameEnd = md.find(" -->", start);
    if (nameEnd == std::string::npos) throw std::invalid_argument("model-format.md: an unterminated generated marker");
    const std::string name = md.substr(start + open.size(), nameEnd - start - open.size());
    const std::string endMarker = close + name + " -->";
    const std::size_t end = md.find(endMarker, nameEnd);
    if (end == std::string::npos)
      throw std::invalid_argument("model-format.md: generated section '" + name + "' has no '" + endMarker + "'");
    const std::string body = name == "quantities" ? quantityTable() : parameterTable(elementKind(name));
    out += md.substr(at, nameEnd + 4 - at) + "\n" + body;
    at = end;
  }
  return out + md.substr(at);
}

}  // namespace hemoloop::model
