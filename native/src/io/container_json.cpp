// container.json of CONTRACT.md. Every key is checked for type, finiteness and
// range; a problem names the file and the key.
#include <cmath>
#include <nlohmann/json.hpp>

#include "json_util.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"

namespace tomodem {

Container parse_container_json(const std::string& text, const std::string& name) {
    const nlohmann::json j = json_util::parse(text, name);
    return json_util::container_from(j, name);
}

Container read_container_json(const std::string& path) { return parse_container_json(read_text_file(path), path); }

std::string format_container_json(const Container& c) { return json_util::container_to(c).dump(2) + "\n"; }

void write_container_json(const std::string& path, const Container& c) {
    write_file_atomic(path, format_container_json(c));
}

namespace json_util {

nlohmann::json parse(const std::string& text, const std::string& name) {
    try {
        return nlohmann::json::parse(text);
    } catch (const nlohmann::json::parse_error& e) {
        // e.byte is the offset of the error: turn it into a line number.
        std::size_t line = 1;
        for (std::size_t i = 0; i < e.byte && i < text.size(); ++i) line += text[i] == '\n';
        std::string what = e.what();
        if (const auto p = what.find("parse error"); p != std::string::npos) what = what.substr(p);
        throw InvalidInput(name + " line " + std::to_string(line) + ": not valid JSON (" + what + ")");
    } catch (const nlohmann::json::exception& e) {
        // A number too large for a double ("1e400") and the like.
        std::string what = e.what();
        if (const auto p = what.find("] "); p != std::string::npos) what = what.substr(p + 2);
        throw InvalidInput(name + ": not valid JSON (" + what + ")");
    }
}

double number(const nlohmann::json& obj, const std::string& key, const std::string& name) {
    const auto it = obj.find(key);
    if (it == obj.end()) throw InvalidInput(name + ": missing key \"" + key + "\"");
    if (!it->is_number()) throw InvalidInput(name + ": key \"" + key + "\" must be a number, got " + it->dump());
    const double v = it->get<double>();
    if (!std::isfinite(v)) throw InvalidInput(name + ": key \"" + key + "\" is not finite");
    return v;
}

std::optional<double> optional_number(const nlohmann::json& obj, const std::string& key, const std::string& name) {
    if (!obj.contains(key) || obj.at(key).is_null()) return std::nullopt;
    return number(obj, key, name);
}

Vec3 vec3(const nlohmann::json& obj, const std::string& key, const std::string& name) {
    const auto it = obj.find(key);
    if (it == obj.end()) throw InvalidInput(name + ": missing key \"" + key + "\"");
    if (!it->is_array() || it->size() != 3) {
        throw InvalidInput(name + ": key \"" + key + "\" must be an array of 3 numbers, got " + it->dump());
    }
    Vec3 v{};
    for (std::size_t i = 0; i < 3; ++i) {
        if (!(*it)[i].is_number()) throw InvalidInput(name + ": key \"" + key + "\" must hold numbers, got " + it->dump());
        v[i] = (*it)[i].get<double>();
        if (!std::isfinite(v[i])) throw InvalidInput(name + ": key \"" + key + "\" is not finite");
    }
    return v;
}

Vec3 unit_vec3(const nlohmann::json& obj, const std::string& key, const std::string& name) {
    Vec3 v = vec3(obj, key, name);
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n < 1e-12) throw InvalidInput(name + ": key \"" + key + "\" is a zero vector");
    if (std::fabs(n - 1.0) > 1e-3) {
        throw InvalidInput(name + ": key \"" + key + "\" must be a unit vector (length " + std::to_string(n) + ")");
    }
    for (auto& x : v) x /= n;
    return v;
}

Container container_from(const nlohmann::json& j, const std::string& name) {
    if (!j.is_object()) throw InvalidInput(name + ": a container must be a JSON object");
    Container c;
    c.axis_point_um = vec3(j, "axis_point_um", name);
    c.axis_dir = unit_vec3(j, "axis_dir", name);
    c.radius_um = number(j, "radius_um", name);
    if (c.radius_um <= 0) throw InvalidInput(name + ": key \"radius_um\" must be positive");
    c.bottom_point_um = vec3(j, "bottom_point_um", name);
    c.bottom_normal = unit_vec3(j, "bottom_normal", name);
    c.hole_radius_um = optional_number(j, "hole_radius_um", name).value_or(0.0);
    if (c.hole_radius_um < 0) throw InvalidInput(name + ": key \"hole_radius_um\" must not be negative");
    if (c.hole_radius_um >= c.radius_um) throw InvalidInput(name + ": key \"hole_radius_um\" must be smaller than radius_um");
    c.hole_depth_um = optional_number(j, "hole_depth_um", name).value_or(0.0);
    if (c.hole_depth_um < 0) throw InvalidInput(name + ": key \"hole_depth_um\" must not be negative");
    if (j.contains("hole_center_um") && !j.at("hole_center_um").is_null()) c.hole_center_um = vec3(j, "hole_center_um", name);
    c.rms_residual_um = optional_number(j, "rms_residual_um", name);
    if (auto n = optional_number(j, "n_beads_used", name)) c.n_beads_used = static_cast<int>(*n);
    if (j.contains("source") && j.at("source").is_string()) c.source = j.at("source").get<std::string>();
    c.stderr_radius_um = optional_number(j, "stderr_radius_um", name);
    c.stderr_axis_deg = optional_number(j, "stderr_axis_deg", name);
    c.stderr_axis_um = optional_number(j, "stderr_axis_um", name);
    c.axis_bottom_angle_deg = optional_number(j, "axis_bottom_angle_deg", name);
    return c;
}

nlohmann::json container_to(const Container& c) {
    nlohmann::json j;
    j["axis_point_um"] = c.axis_point_um;
    j["axis_dir"] = c.axis_dir;
    j["radius_um"] = c.radius_um;
    j["bottom_point_um"] = c.bottom_point_um;
    j["bottom_normal"] = c.bottom_normal;
    j["hole_radius_um"] = c.hole_radius_um;
    j["hole_depth_um"] = c.hole_depth_um;
    j["hole_center_um"] = c.hole_center();
    if (c.rms_residual_um) j["rms_residual_um"] = *c.rms_residual_um;
    if (c.n_beads_used) j["n_beads_used"] = *c.n_beads_used;
    if (!c.source.empty()) j["source"] = c.source;
    if (c.stderr_radius_um) j["stderr_radius_um"] = *c.stderr_radius_um;
    if (c.stderr_axis_deg) j["stderr_axis_deg"] = *c.stderr_axis_deg;
    if (c.stderr_axis_um) j["stderr_axis_um"] = *c.stderr_axis_um;
    if (c.axis_bottom_angle_deg) j["axis_bottom_angle_deg"] = *c.axis_bottom_angle_deg;
    return j;
}

}  // namespace json_util
}  // namespace tomodem
