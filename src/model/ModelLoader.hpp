#pragma once
// Reading a model file (JSON, or openBF YAML through the importer) into a validated Model.
// Every problem found is reported, all at once, each naming the file, the JSON path, the vessel
// or element, the value and what is accepted. Nothing runs on a model that has errors.

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/Model.hpp"

namespace hemoloop::model {

struct ModelIssue {
  std::string path;     ///< JSON pointer, e.g. /vessels/3/length
  std::string message;  ///< what is wrong, with the value and the accepted range
};

class ModelError : public std::runtime_error {
 public:
  ModelError(std::string file, std::vector<ModelIssue> issues);
  const std::vector<ModelIssue>& issues() const { return issues_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<ModelIssue> issues_;
};

/// Parses and validates. `file` is used in messages and to resolve relative paths.
Model loadModel(const nlohmann::json& doc, const std::string& file);
/// Reads the file (JSON; .yaml/.yml goes through the openBF importer) and loads it.
Model loadModelFile(const std::string& path);
/// Parses JSON text; malformed JSON becomes a ModelError with line and column.
nlohmann::json parseJsonFile(const std::string& path);

/// Unit conversion factors to SI for the model file's "units" block.
struct Units {
  double length = 1.0;    ///< to m
  double pressure = 1.0;  ///< to Pa
  std::string lengthName = "m", pressureName = "Pa";
  double flow() const { return length * length * length; }        ///< length³/s → m³/s
  double volume() const { return length * length * length; }      ///< length³ → m³
  double resistance() const { return pressure / flow(); }          ///< pressure·s/length³
  double compliance() const { return volume() / pressure; }        ///< length³/pressure
  double inertance() const { return pressure / flow(); }           ///< pressure·s²/length³
  double elastance() const { return pressure / volume(); }         ///< pressure/length³
};

}  // namespace hemoloop::model
