// Checked JSON access shared by the contract's JSON readers (container, scene,
// reports). Internal to the io concern; other concerns include it from
// "io/json_util.hpp" only to read or write contract JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tomodem/container.hpp"

namespace tomodem::json_util {

// Parses text; a syntax error names the file and line.
nlohmann::json parse(const std::string& text, const std::string& name);
// A finite number under key; errors name the file and key.
double number(const nlohmann::json& obj, const std::string& key, const std::string& name);
std::optional<double> optional_number(const nlohmann::json& obj, const std::string& key, const std::string& name);
Vec3 vec3(const nlohmann::json& obj, const std::string& key, const std::string& name);
// A vector of length 1 (within 1e-3, then normalised).
Vec3 unit_vec3(const nlohmann::json& obj, const std::string& key, const std::string& name);

Container container_from(const nlohmann::json& j, const std::string& name);
nlohmann::json container_to(const Container& c);

}  // namespace tomodem::json_util
