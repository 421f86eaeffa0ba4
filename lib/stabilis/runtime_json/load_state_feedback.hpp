// Loads a `stabilis export --format json` document (schema "stabilis.runtime" v1) into the
// runtime's StateFeedbackParams<N, M>, for desktop / ROS nodes that read gains at start-up
// instead of compiling them in. Optional target Stabilis::runtime_json (header-only, needs
// nlohmann_json; allocates while loading — never in the control loop).
//
// Reads the same doubles the generated headers hold (both are written with 17 significant
// digits; non-finite limits are the strings "inf" / "-inf").
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <string>

#include "stabilis/runtime/state_feedback.hpp"

namespace stabilis::runtime_json {

namespace internal {

inline bool ReadDouble(const nlohmann::json& v, double* out) {
  if (v.is_number()) {
    *out = v.get<double>();
    return true;
  }
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s == "inf") *out = std::numeric_limits<double>::infinity();
    else if (s == "-inf") *out = -std::numeric_limits<double>::infinity();
    else return false;  // "nan" is never a valid runtime parameter
    return true;
  }
  return false;
}

template <int K>
inline bool ReadArray(const nlohmann::json& v, const std::string& what, double (&out)[K], std::string* error) {
  if (!v.is_array() || v.size() != static_cast<size_t>(K)) {
    *error = "'" + what + "' must be an array of " + std::to_string(K) + " numbers";
    return false;
  }
  for (int i = 0; i < K; ++i) {
    if (!ReadDouble(v[static_cast<size_t>(i)], &out[i])) {
      *error = "'" + what + "[" + std::to_string(i) + "]' is not a number";
      return false;
    }
  }
  return true;
}

template <int K>
inline bool ReadVector(const nlohmann::json& doc, const char* key, double (&out)[K], std::string* error) {
  if (!doc.contains(key)) {
    *error = std::string("'") + key + "' is missing";
    return false;
  }
  return ReadArray<K>(doc[key], key, out, error);
}

}  // namespace internal

// Fills *params from `doc`. Returns false with a message in *error when the document is not a
// stabilis.runtime v1 document for N states and M inputs, or fails runtime::IsValid.
template <int N, int M>
bool LoadStateFeedbackParams(const nlohmann::json& doc, runtime::StateFeedbackParams<N, M>* params,
                             std::string* error) {
  if (!doc.is_object() || doc.value("schema", std::string()) != "stabilis.runtime" ||
      doc.value("schema_version", 0) != 1) {
    *error = "not a stabilis.runtime version 1 document";
    return false;
  }
  runtime::StateFeedbackParams<N, M> p{};
  if (!doc.contains("K") || !doc["K"].is_array() || doc["K"].size() != static_cast<size_t>(M)) {
    *error = "'K' must have " + std::to_string(M) + " rows (one per input)";
    return false;
  }
  for (int i = 0; i < M; ++i) {
    if (!internal::ReadArray<N>(doc["K"][static_cast<size_t>(i)], "K[" + std::to_string(i) + "]", p.K[i], error)) {
      return false;
    }
  }
  if (!internal::ReadVector<N>(doc, "x_star", p.x_star, error) ||
      !internal::ReadVector<M>(doc, "u_star", p.u_star, error) ||
      !internal::ReadVector<M>(doc, "u_min", p.u_min, error) ||
      !internal::ReadVector<M>(doc, "u_max", p.u_max, error) ||
      !internal::ReadVector<M>(doc, "rate_limit", p.rate_limit, error)) {
    return false;
  }
  if (!doc.contains("sample_period") || !internal::ReadDouble(doc["sample_period"], &p.sample_period)) {
    *error = "'sample_period' must be a number";
    return false;
  }
  if (!runtime::IsValid(p)) {
    *error = "the parameters are not valid for the runtime (non-finite gains, u_min > u_max, "
             "or rate limits without a sample period)";
    return false;
  }
  *params = p;
  return true;
}

}  // namespace stabilis::runtime_json
