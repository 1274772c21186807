#include "tomodem/sensitivity.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "tomodem/dem.hpp"
#include "tomodem/error.hpp"
#include "tomodem/io.hpp"
#include "tomodem/plot.hpp"

namespace tomodem {

namespace {

std::string num(double v) {
    char buf[64];
    auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, p);
}

std::uint64_t splitmix(std::uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

std::uint64_t fnv1a(const std::string& s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

// Identifies the scene a sweep belongs to: beads, container, material, phases, step.
std::string scene_fingerprint(const Scene& s) {
    std::ostringstream o;
    o << format_beads_csv(s.beads) << format_container_json(s.container) << num(s.material.density_kg_m3) << ','
      << num(s.material.restitution) << ',' << num(s.material.contact_time_s) << ',' << num(s.material.friction) << ','
      << num(s.material.tangential_restitution) << ',' << num(s.material.tangential_contact_time_s) << ','
      << num(s.time_step_s) << ',' << num(s.gravity_m_s2[0]) << ',' << num(s.gravity_m_s2[1]) << ','
      << num(s.gravity_m_s2[2]);
    for (const auto& p : s.phases) o << ';' << p.name << ',' << num(p.duration_s) << ',' << (p.hole == HoleState::Open);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a(o.str())));
    return hex;
}

double eta_by_id(const BeadList& ref, const BeadList& other) {
    std::unordered_map<std::int64_t, const Bead*> by_id;
    for (const auto& b : ref) by_id[b.id] = &b;
    double sum = 0;
    for (const auto& b : other) {
        const auto it = by_id.find(b.id);
        if (it == by_id.end()) continue;
        for (int a = 0; a < 3; ++a) sum += std::pow(b.centre_um[a] - it->second->centre_um[a], 2);
    }
    return std::sqrt(sum);
}

struct Outcome {
    BeadList settle, final_state;
    double energy0_J = 0;
    bool jammed = false;
    int discharged = 0;
};

Outcome run_scene(const Scene& scene, const std::atomic<bool>& stop) {
    Outcome out;
    SimulationOptions so;
    so.threads = 1;
    bool have_energy = false;
    so.observer.on_energy = [&](const EnergySample& e) {
        if (!have_energy) out.energy0_J = e.elastic_J, have_energy = true;
    };
    bool have_settle = false;
    so.observer.on_phase_end = [&](const SimulationSnapshot& s) {
        if (!have_settle && s.beads) out.settle = *s.beads, have_settle = true;
    };
    const Progress p([&stop](double, std::string_view) { return !stop.load(); }, "simulate");
    SimulationResult r = simulate(scene, so, p);
    out.final_state = std::move(r.beads);
    if (!have_settle) out.settle = out.final_state;
    out.jammed = r.jammed;
    out.discharged = static_cast<int>(r.discharged_ids.size());
    return out;
}

const char* kHeader = "type,eps_um,replicate,eta_settle_um,eta_final_um,energy_J,jammed,discharged,redraws";

std::string format_row(const SensitivityRun& r) {
    return to_string(r.type) + ',' + num(r.eps_um) + ',' + std::to_string(r.replicate) + ',' + num(r.eta_settle_um) + ',' +
           num(r.eta_final_um) + ',' + num(r.energy_J) + ',' + (r.jammed ? "1" : "0") + ',' + std::to_string(r.discharged) +
           ',' + std::to_string(r.redraws);
}

using RunKey = std::tuple<int, double, int>;
RunKey key_of(const SensitivityRun& r) { return {static_cast<int>(r.type), r.eps_um, r.replicate}; }

// Reads the finished rows of an earlier (possibly killed) sweep; a torn last
// line is dropped.
std::map<RunKey, SensitivityRun> read_finished(const std::string& path) {
    std::map<RunKey, SensitivityRun> done;
    std::ifstream in(path);
    if (!in) return done;
    std::string line;
    std::getline(in, line);
    if (line != kHeader) throw InvalidInput(path + ": not a runs.csv of this TomoDEM version (header '" + line + "')");
    while (std::getline(in, line)) {
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        if (f.size() != 9) continue;
        try {
            SensitivityRun r;
            r.type = parse_perturbation_type(f[0]);
            std::size_t used = 0;
            r.eps_um = std::stod(f[1]);
            r.replicate = std::stoi(f[2]);
            r.eta_settle_um = std::stod(f[3]);
            r.eta_final_um = std::stod(f[4]);
            r.energy_J = std::stod(f[5], &used);
            r.jammed = f[6] == "1";
            r.discharged = std::stoi(f[7]);
            r.redraws = std::stoul(f[8]);
            done[key_of(r)] = r;
        } catch (const std::exception&) {
            continue;  // a torn line from a kill: the run is simply redone
        }
    }
    return done;
}

void plot_sweep(const std::vector<SensitivityRun>& runs, const std::string& dir) {
    struct Fig {
        const char* file;
        const char* title;
        const char* y;
        double SensitivityRun::*field;
    };
    const Fig figs[] = {{"eta_settle.png", "eta after settling against epsilon", "eta_settle (um)", &SensitivityRun::eta_settle_um},
                        {"eta_final.png", "eta at the end against epsilon (Fig. 16)", "eta_final (um)", &SensitivityRun::eta_final_um},
                        {"energy.png", "Perturbation energy against epsilon (Fig. 17)", "E (J)", &SensitivityRun::energy_J}};
    for (const auto& fig : figs) {
        Plot p(fig.title, "epsilon (um)", fig.y);
        p.log_y();
        for (PerturbationType t : {PerturbationType::I, PerturbationType::II, PerturbationType::III}) {
            std::map<double, std::pair<double, int>> mean;
            std::vector<double> xs, ys;
            for (const auto& r : runs) {
                if (r.type != t) continue;
                xs.push_back(r.eps_um), ys.push_back(r.*fig.field);
                auto& m = mean[r.eps_um];
                m.first += r.*fig.field, ++m.second;
            }
            if (xs.empty()) continue;
            std::vector<double> mx, my;
            for (const auto& [e, m] : mean) mx.push_back(e), my.push_back(m.first / m.second);
            p.line(mx, my, "type " + to_string(t));
            p.points(xs, ys);
        }
        p.write_png((std::filesystem::path(dir) / fig.file).string());
    }
}

}  // namespace

std::vector<double> parse_eps_range(const std::string& text) {
    auto parse = [&](const std::string& s) {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v <= 0) {
            throw InvalidInput("--eps-um: '" + s + "' in '" + text + "' must be a positive number");
        }
        return v;
    };
    std::vector<double> out;
    if (std::count(text.begin(), text.end(), ':') == 2) {
        const auto a = text.find(':'), b = text.find(':', a + 1);
        const double lo = parse(text.substr(0, a)), hi = parse(text.substr(a + 1, b - a - 1)), step = parse(text.substr(b + 1));
        if (hi < lo) throw InvalidInput("--eps-um: '" + text + "': the end is below the start");
        const long n = std::lround(std::floor((hi - lo) / step + 1e-9));
        if (n > 10000) throw InvalidInput("--eps-um: '" + text + "' makes more than 10000 intensities");
        for (long i = 0; i <= n; ++i) out.push_back(lo + i * step);
        if (hi - out.back() > 1e-9 * hi) out.push_back(hi);  // both ends included
    } else {
        std::stringstream ss(text);
        for (std::string x; std::getline(ss, x, ',');) out.push_back(parse(x));
    }
    if (out.empty()) throw InvalidInput("--eps-um: no intensity in '" + text + "'");
    return out;
}

std::uint64_t sensitivity_seed(std::uint64_t scene_seed, PerturbationType type, double eps_um, int replicate) {
    std::uint64_t bits;
    std::memcpy(&bits, &eps_um, sizeof bits);
    return splitmix(splitmix(splitmix(scene_seed) ^ (static_cast<std::uint64_t>(type) + 1)) ^ bits) ^
           splitmix(static_cast<std::uint64_t>(replicate) + 0x51ED);
}

SensitivityResult run_sensitivity(const Scene& scene, const SensitivityPlan& plan, const std::string& dir,
                                  const SensitivityOptions& options, const Progress& progress) {
    if (plan.types.empty()) throw InvalidInput("sensitivity: no perturbation type");
    if (plan.eps_um.empty()) throw InvalidInput("sensitivity: no intensity epsilon");
    if (plan.replicates < 1 || plan.replicates > 1000) throw InvalidInput("sensitivity: --replicates must be 1 to 1000");
    for (double e : plan.eps_um)
        if (!(e > 0) || !std::isfinite(e)) throw InvalidInput("sensitivity: epsilon " + num(e) + " um must be positive");
    validate_scene(scene);
    std::filesystem::create_directories(dir);
    const auto at = [&](const char* f) { return (std::filesystem::path(dir) / f).string(); };

    // The sweep belongs to one scene: refuse to mix runs of two scenes.
    const std::string fingerprint = scene_fingerprint(scene);
    const std::string runs_path = at("runs.csv");
    std::map<RunKey, SensitivityRun> done;
    if (!options.restart && std::filesystem::exists(at("sweep.json"))) {
        const auto j = nlohmann::json::parse(read_text_file(at("sweep.json")), nullptr, false);
        if (j.is_discarded() || !j.contains("scene_fingerprint") || j["scene_fingerprint"] != fingerprint) {
            throw InvalidInput(dir + " holds a sensitivity sweep of another scene; use another --out or --restart");
        }
        done = read_finished(runs_path);
    }
    nlohmann::json sweep;
    sweep["scene_fingerprint"] = fingerprint;
    sweep["types"] = nlohmann::json::array();
    for (auto t : plan.types) sweep["types"].push_back(to_string(t));
    sweep["eps_um"] = plan.eps_um;
    sweep["replicates"] = plan.replicates;
    sweep["seed"] = scene.seed;
    write_file_atomic(at("sweep.json"), sweep.dump(2) + "\n");

    // The plan in sweep order, and what is left to do.
    std::vector<SensitivityRun> all;
    for (auto t : plan.types)
        for (double e : plan.eps_um)
            for (int r = 0; r < plan.replicates; ++r) {
                SensitivityRun run;
                run.type = t, run.eps_um = e, run.replicate = r;
                all.push_back(run);
            }
    std::vector<std::size_t> pending;
    for (std::size_t i = 0; i < all.size(); ++i) {
        const auto it = done.find(key_of(all[i]));
        if (it != done.end()) all[i] = it->second;
        else pending.push_back(i);
    }

    // Rewrite what survived of runs.csv (a torn last line is gone), then append.
    {
        std::ostringstream o;
        o << kHeader << '\n';
        for (const auto& [k, r] : done) o << format_row(r) << '\n';
        write_file_atomic(runs_path, o.str());
    }

    std::atomic<bool> stop{false};
    Outcome reference;
    {
        // The unperturbed reference, kept on disk for a resumed sweep.
        if (!options.restart && !done.empty() && std::filesystem::exists(at("reference_settle.csv")) &&
            std::filesystem::exists(at("reference_final.csv")) && std::filesystem::exists(at("reference.json"))) {
            reference.settle = read_beads_csv(at("reference_settle.csv"));
            reference.final_state = read_beads_csv(at("reference_final.csv"));
            const auto j = nlohmann::json::parse(read_text_file(at("reference.json")));
            reference.energy0_J = j.at("energy_J").get<double>();
            reference.jammed = j.at("jammed").get<bool>();
        } else {
            progress.report(0.0);
            reference = run_scene(scene, stop);
            write_beads_csv(at("reference_settle.csv"), reference.settle);
            write_beads_csv(at("reference_final.csv"), reference.final_state);
            nlohmann::json j;
            j["energy_J"] = reference.energy0_J;
            j["jammed"] = reference.jammed;
            j["discharged"] = reference.discharged;
            write_file_atomic(at("reference.json"), j.dump(2) + "\n");
        }
    }

    std::mutex mutex;
    std::condition_variable wake;
    std::size_t next = 0, finished = 0;
    std::exception_ptr failure;
    std::ofstream append(runs_path, std::ios::app);
    if (!append) throw IoError("cannot append to " + runs_path);
    auto worker = [&] {
        while (true) {
            std::size_t job;
            {
                std::lock_guard<std::mutex> lock(mutex);
                if (stop || failure || next >= pending.size()) return;
                job = pending[next++];
            }
            try {
                SensitivityRun& run = all[job];
                const Perturbation p =
                    perturb_beads(scene.beads, run.type, run.eps_um, sensitivity_seed(scene.seed, run.type, run.eps_um, run.replicate));
                Scene perturbed = scene;
                perturbed.beads = p.beads;
                const Outcome o = run_scene(perturbed, stop);
                run.eta_settle_um = eta_by_id(reference.settle, o.settle);
                run.eta_final_um = eta_by_id(reference.final_state, o.final_state);
                run.energy_J = o.energy0_J;
                run.jammed = o.jammed;
                run.discharged = o.discharged;
                run.redraws = p.redraws;
                std::lock_guard<std::mutex> lock(mutex);
                append << format_row(run) << '\n';
                append.flush();
                ++finished;
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex);
                if (!failure) failure = std::current_exception();
                stop = true;
            }
            wake.notify_all();
        }
    };
    int workers = options.workers > 0 ? options.workers : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    workers = std::min<int>(workers, std::max<std::size_t>(1, pending.size()));
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) pool.emplace_back(worker);
    // Progress is reported from this thread only; a cancel stops the workers
    // at their next progress check (their finished rows are kept).
    std::exception_ptr cancelled;
    {
        std::unique_lock<std::mutex> lock(mutex);
        while (finished < pending.size() && !failure && !(stop && cancelled)) {
            wake.wait_for(lock, std::chrono::milliseconds(200));
            const double f = pending.empty() ? 1.0 : static_cast<double>(finished) / pending.size();
            lock.unlock();
            try {
                progress.report(f);
            } catch (...) {
                cancelled = std::current_exception();
                stop = true;
            }
            lock.lock();
            if (cancelled) break;
        }
    }
    for (auto& t : pool) t.join();
    append.close();
    if (failure && !cancelled) {
        try {
            std::rethrow_exception(failure);
        } catch (const Cancelled&) {
        }
    }
    if (cancelled) std::rethrow_exception(cancelled);

    // Sweep order, so the file's bytes do not depend on scheduling.
    std::ostringstream o;
    o << kHeader << '\n';
    for (const auto& r : all) o << format_row(r) << '\n';
    write_file_atomic(runs_path, o.str());
    plot_sweep(all, dir);

    SensitivityResult result;
    result.runs = all;
    result.reference_energy_J = reference.energy0_J;
    result.reference_jammed = reference.jammed;
    result.runs_executed = static_cast<int>(finished);
    return result;
}

}  // namespace tomodem
