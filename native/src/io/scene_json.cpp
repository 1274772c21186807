// scene.json of CONTRACT.md: the input of a simulation. Paths inside it are
// relative to the scene file. Every key is checked for type and range here;
// the physics checks (beads inside the container, a stable step) are the
// engine's (tomodem::validate_scene). Unknown top-level keys are ignored (other
// tools add their own); unknown keys inside "material" or a phase are refused,
// since there a typo would silently change the physics.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "json_util.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/scene.hpp"

namespace tomodem {

namespace {

namespace fs = std::filesystem;

const nlohmann::json& object_at(const nlohmann::json& j, const std::string& key, const std::string& name) {
    const auto it = j.find(key);
    if (it == j.end()) throw InvalidInput(name + ": missing key \"" + key + "\"");
    if (!it->is_object()) throw InvalidInput(name + ": key \"" + key + "\" must be an object, got " + it->dump());
    return *it;
}

std::string string_at(const nlohmann::json& j, const std::string& key, const std::string& name) {
    const auto it = j.find(key);
    if (it == j.end()) throw InvalidInput(name + ": missing key \"" + key + "\"");
    if (!it->is_string() || it->get<std::string>().empty()) {
        throw InvalidInput(name + ": key \"" + key + "\" must be a non-empty string, got " + it->dump());
    }
    return it->get<std::string>();
}

void only_keys(const nlohmann::json& j, const std::set<std::string>& allowed, const std::string& where) {
    for (const auto& [k, v] : j.items()) {
        if (!allowed.count(k)) throw InvalidInput(where + ": unknown key \"" + k + "\"");
    }
}

std::string resolve(const std::string& scene_path, const std::string& rel) {
    const fs::path p(rel);
    if (p.is_absolute()) return rel;
    return (fs::path(scene_path).parent_path() / p).lexically_normal().string();
}

}  // namespace

Scene read_scene_json(const std::string& path) {
    const nlohmann::json j = json_util::parse(read_text_file(path), path);
    if (!j.is_object()) throw InvalidInput(path + ": a scene must be a JSON object");
    Scene s;

    s.beads_csv = string_at(j, "beads_csv", path);
    if (j.contains("container") == j.contains("container_json")) {
        throw InvalidInput(path + ": give exactly one of \"container\" (inline) or \"container_json\" (a file)");
    }
    if (j.contains("container")) {
        s.container = json_util::container_from(object_at(j, "container", path), path + " key \"container\"");
    } else {
        s.container_json = string_at(j, "container_json", path);
        s.container = read_container_json(resolve(path, s.container_json));
    }

    if (j.contains("material")) {
        const nlohmann::json& m = object_at(j, "material", path);
        const std::string where = path + " key \"material\"";
        only_keys(m, {"density_kg_m3", "restitution", "contact_time_s", "friction", "tangential_restitution",
                      "tangential_contact_time_s"},
                  where);
        Material& mat = s.material;
        mat.density_kg_m3 = json_util::optional_number(m, "density_kg_m3", where).value_or(mat.density_kg_m3);
        mat.restitution = json_util::optional_number(m, "restitution", where).value_or(mat.restitution);
        mat.contact_time_s = json_util::optional_number(m, "contact_time_s", where).value_or(mat.contact_time_s);
        mat.friction = json_util::optional_number(m, "friction", where).value_or(mat.friction);
        mat.tangential_restitution = json_util::optional_number(m, "tangential_restitution", where).value_or(-1.0);
        mat.tangential_contact_time_s = json_util::optional_number(m, "tangential_contact_time_s", where).value_or(-1.0);
        auto check = [&](bool ok, const char* key, double v) {
            if (!ok) throw InvalidInput(where + ": \"" + key + "\" is out of range: " + nlohmann::json(v).dump());
        };
        check(mat.density_kg_m3 > 0, "density_kg_m3 (> 0)", mat.density_kg_m3);
        check(mat.restitution > 0 && mat.restitution <= 1, "restitution (0 < e <= 1)", mat.restitution);
        check(mat.contact_time_s > 0, "contact_time_s (> 0)", mat.contact_time_s);
        check(mat.friction >= 0, "friction (>= 0)", mat.friction);
        if (m.contains("tangential_restitution"))
            check(mat.tangential_restitution > 0 && mat.tangential_restitution <= 1, "tangential_restitution (0 < e <= 1)",
                  mat.tangential_restitution);
        if (m.contains("tangential_contact_time_s"))
            check(mat.tangential_contact_time_s > 0, "tangential_contact_time_s (> 0)", mat.tangential_contact_time_s);
    }
    if (j.contains("gravity_m_s2")) s.gravity_m_s2 = json_util::vec3(j, "gravity_m_s2", path);
    s.time_step_s = json_util::number(j, "time_step_s", path);
    if (!(s.time_step_s > 0)) throw InvalidInput(path + ": key \"time_step_s\" must be positive");

    const auto ph = j.find("phases");
    if (ph == j.end() || !ph->is_array() || ph->empty()) {
        throw InvalidInput(path + ": key \"phases\" must be a non-empty array of {name, duration_s, hole}");
    }
    for (std::size_t k = 0; k < ph->size(); ++k) {
        const std::string where = path + " phases[" + std::to_string(k) + "]";
        const nlohmann::json& p = (*ph)[k];
        if (!p.is_object()) throw InvalidInput(where + ": must be an object");
        only_keys(p, {"name", "duration_s", "hole"}, where);
        Phase phase;
        phase.name = string_at(p, "name", where);
        phase.duration_s = json_util::number(p, "duration_s", where);
        if (!(phase.duration_s > 0)) {
            throw InvalidInput(where + ": key \"duration_s\" of phase '" + phase.name + "' must be positive, got " +
                               nlohmann::json(phase.duration_s).dump());
        }
        const std::string hole = string_at(p, "hole", where);
        if (hole == "closed") phase.hole = HoleState::Closed;
        else if (hole == "open") phase.hole = HoleState::Open;
        else throw InvalidInput(where + ": key \"hole\" must be \"closed\" or \"open\", got \"" + hole + "\"");
        s.phases.push_back(phase);
    }
    if (j.contains("snapshot_every_s")) {
        s.snapshot_every_s = json_util::number(j, "snapshot_every_s", path);
        if (s.snapshot_every_s < 0) throw InvalidInput(path + ": key \"snapshot_every_s\" must be >= 0 (0: none)");
    }
    if (j.contains("seed")) {
        const auto& v = j.at("seed");
        if (!v.is_number_integer() || v.get<long long>() < 0) {
            throw InvalidInput(path + ": key \"seed\" must be a non-negative integer, got " + v.dump());
        }
        s.seed = v.get<std::uint64_t>();
    }
    if (j.contains("allow_large_time_step")) {
        if (!j.at("allow_large_time_step").is_boolean()) throw InvalidInput(path + ": key \"allow_large_time_step\" must be true or false");
        s.allow_large_time_step = j.at("allow_large_time_step").get<bool>();
    }
    if (j.contains("preset") && j.at("preset").is_string()) s.preset = j.at("preset").get<std::string>();

    s.beads = read_beads_csv(resolve(path, s.beads_csv));
    return s;
}

void write_scene_json(const std::string& path, const Scene& s) {
    if (s.beads_csv.empty()) throw InvalidInput(path + ": the scene has no beads_csv path to write (set Scene::beads_csv)");
    nlohmann::ordered_json j;
    j["beads_csv"] = s.beads_csv;
    if (!s.container_json.empty()) {
        j["container_json"] = s.container_json;
    } else {
        j["container"] = nlohmann::ordered_json::parse(json_util::container_to(s.container).dump());
    }
    nlohmann::ordered_json m;
    m["density_kg_m3"] = s.material.density_kg_m3;
    m["restitution"] = s.material.restitution;
    m["contact_time_s"] = s.material.contact_time_s;
    m["friction"] = s.material.friction;
    if (s.material.tangential_restitution > 0) m["tangential_restitution"] = s.material.tangential_restitution;
    if (s.material.tangential_contact_time_s > 0) m["tangential_contact_time_s"] = s.material.tangential_contact_time_s;
    j["material"] = m;
    j["gravity_m_s2"] = s.gravity_m_s2;
    j["time_step_s"] = s.time_step_s;
    nlohmann::ordered_json phases = nlohmann::ordered_json::array();
    for (const Phase& p : s.phases) {
        nlohmann::ordered_json q;
        q["name"] = p.name;
        q["duration_s"] = p.duration_s;
        q["hole"] = p.hole == HoleState::Closed ? "closed" : "open";
        phases.push_back(q);
    }
    j["phases"] = phases;
    j["snapshot_every_s"] = s.snapshot_every_s;
    j["seed"] = s.seed;
    if (s.allow_large_time_step) j["allow_large_time_step"] = true;
    if (!s.preset.empty()) j["preset"] = s.preset;
    write_file_atomic(path, j.dump(2) + "\n");
}

}  // namespace tomodem
