// tarsus-bench: "How many spiders can I animate at 60 Hz on this machine, and what does
// each feature cost?" Sweeps crowd size, threads, LOD and features; prints a table and
// writes JSON, CSV and gnuplot plots.
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "bench_cli.h"
#include "crowd_bench.h"
#include "tarsus/core/atomic_file.h"
#include "tarsus/core/timer.h"
#include "tarsus/scene/assets.h"

using namespace tarsus;
using namespace tarsus::bench;

namespace {

std::string machineDescription() {
    std::ifstream f("/proc/cpuinfo");
    std::string line, model = "unknown";
    while (std::getline(f, line))
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

nlohmann::json toJson(const BenchResult& r) {
    const loco::Metrics& m = r.metrics;
    nlohmann::json stages = nlohmann::json::object(), recovery = nlohmann::json::object(),
                   wins = nlohmann::json::object();
    for (size_t k = 0; k < loco::kFrameStageCount; ++k)
        stages[loco::frameStageName(k)] = {{"us", r.frame_stage_us[k]},
                                           {"rays", r.frame_stage_rays[k]}};
    for (size_t k = 0; k < loco::kRecoveryRungs; ++k) {
        recovery[loco::recoveryRungName(loco::RecoveryRung(k))] = m.recovery[k];
        wins[loco::recoveryRungName(loco::RecoveryRung(k))] = m.recovery_wins[k];
    }
    nlohmann::json metrics = nlohmann::json::object();
    for (const loco::MetricField& f : loco::metricFields()) {
        if (f.real)
            metrics[f.name] = m.*f.real;
        else
            metrics[f.name] = m.*f.count;
    }
    metrics["recovery"] = recovery;
    metrics["recovery_wins"] = wins;
    return {
        {"creatures", r.config.creatures},
        {"threads", r.config.threads},
        {"lod", r.config.lod ? "on" : "off"},
        {"species", r.config.species},
        {"trajectories", r.config.trajectories},
        {"ik", ikName(r.config.ik)},
        {"steps", r.steps},
        {"warmup_steps", r.warmup_steps},
        {"wall_s", r.wall_s},
        {"step_ms_median", r.step_ms_median},
        {"step_ms_p95", r.step_ms_p95},
        {"us_per_creature", r.us_per_creature},
        {"stages_us",
         {{"controller", r.stages_us.controller},
          {"gait", r.stages_us.gait},
          {"planner", r.stages_us.planner},
          {"pelvis", r.stages_us.pelvis},
          {"ik", r.stages_us.ik}}},
        {"frame_stages", stages},
        {"rays_per_step", r.rays_per_step},
        {"lod_counts",
         {{"full", r.lod_counts[0]},
          {"reduced", r.lod_counts[1]},
          {"coarse", r.lod_counts[2]},
          {"offscreen", r.lod_counts[3]}}},
        {"metrics", metrics},
        {"state_bytes_per_creature", r.state_bytes_per_creature},
        {"peak_rss_mb", r.peak_rss_mb},
    };
}

std::string csvHeader() {
    return "creatures,threads,lod,species,trajectories,ik,step_ms_median,step_ms_p95,us_per_"
           "creature,"
           "controller_us,gait_us,planner_us,pelvis_us,ik_us,rays_per_step,stance_slide_mm_max,"
           "penetration_mm_max,ik_error_mm_p99,footstep_failures,steps_taken,nan_count,"
           "state_bytes_per_creature,peak_rss_mb,steps,wall_s\n";
}

std::string csvRow(const BenchResult& r) {
    char buf[1024];
    std::snprintf(
        buf, sizeof buf,
        "%d,%d,%s,%s,%d,%s,%.4f,%.4f,%.4f,%.2f,%.2f,%.2f,%.2f,%.2f,%.1f,%.4f,%.3f,%.4f,%llu,%llu,%"
        "llu,%.0f,%.1f,%d,%.1f\n",
        r.config.creatures, r.config.threads, r.config.lod ? "on" : "off", r.config.species.c_str(),
        r.config.trajectories ? 1 : 0, ikName(r.config.ik), r.step_ms_median, r.step_ms_p95,
        r.us_per_creature, r.stages_us.controller, r.stages_us.gait, r.stages_us.planner,
        r.stages_us.pelvis, r.stages_us.ik, r.rays_per_step, r.metrics.stance_slide_mm_max,
        r.metrics.penetration_mm_max, r.metrics.ik_error_mm_p99,
        (unsigned long long)r.metrics.footstep_failures, (unsigned long long)r.metrics.steps_taken,
        (unsigned long long)r.metrics.nan_count, r.state_bytes_per_creature, r.peak_rss_mb, r.steps,
        r.wall_s);
    return buf;
}

void printRow(const BenchResult& r) {
    std::printf("%9d %3d %-4s %-10s %-5s %-21s %10.3f %10.3f %9.2f %8.0f %8.3f %8.3f %6llu %5d\n",
                r.config.creatures, r.config.threads, r.config.lod ? "on" : "off",
                r.config.species.c_str(), r.config.trajectories ? "on" : "off", ikName(r.config.ik),
                r.step_ms_median, r.step_ms_p95, r.us_per_creature, r.rays_per_step,
                r.metrics.stance_slide_mm_max, r.metrics.ik_error_mm_p99,
                (unsigned long long)r.metrics.nan_count, r.steps);
}

// gnuplot PNGs: step time against creatures per thread count (and LOD), the cost per
// creature, and the stage breakdown.
Status writePlots(const std::string& dir, const std::vector<BenchResult>& runs) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    std::ostringstream data;
    std::set<std::pair<int, bool>> series;
    for (const auto& r : runs)
        if (r.config.trajectories && r.config.ik == loco::IkSolverKind::kConstrainedFabrik)
            series.insert({r.config.threads, r.config.lod});
    std::string plot_step, plot_cost;
    int block = 0;
    for (auto [threads, lod] : series) {
        std::vector<const BenchResult*> rs;
        for (const auto& r : runs)
            if (r.config.threads == threads && r.config.lod == lod && r.config.trajectories &&
                r.config.ik == loco::IkSolverKind::kConstrainedFabrik)
                rs.push_back(&r);
        std::sort(rs.begin(), rs.end(),
                  [](auto* a, auto* b) { return a->config.creatures < b->config.creatures; });
        data << "# threads=" << threads << " lod=" << (lod ? "on" : "off") << "\n";
        for (auto* r : rs)
            data << r->config.creatures << " " << r->step_ms_median << " " << r->us_per_creature
                 << "\n";
        data << "\n\n";
        const std::string title = std::to_string(threads) +
                                  (threads == 1 ? " thread" : " threads") + ", LOD " +
                                  (lod ? "on" : "off");
        plot_step += (plot_step.empty() ? "" : ", ") + std::string("'bench.dat' index ") +
                     std::to_string(block) + " using 1:2 with linespoints title '" + title + "'";
        plot_cost += (plot_cost.empty() ? "" : ", ") + std::string("'bench.dat' index ") +
                     std::to_string(block) + " using 1:3 with linespoints title '" + title + "'";
        ++block;
    }
    if (block == 0) return Error{dir + ": nothing to plot"};
    // Stage breakdown of the default-feature runs with 2 threads (or the largest count).
    std::ostringstream stages;
    for (const auto& r : runs)
        if (r.config.trajectories && r.config.ik == loco::IkSolverKind::kConstrainedFabrik &&
            !r.config.lod) {
            // Per creature, so that crowds of 1 and 100,000 share one linear axis.
            const double n = double(r.config.creatures);
            stages << r.config.creatures << "x" << r.config.threads << "t"
                   << (r.config.species == "mixed" ? "-mixed " : " ") << r.stages_us.controller / n
                   << " " << r.stages_us.gait / n << " " << r.stages_us.planner / n << " "
                   << r.stages_us.pelvis / n << " " << r.stages_us.ik / n << "\n";
        }
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,560\nset grid\nset key left top\nset logscale x\n"
       << "set xlabel 'creatures'\n"
       << "set output 'step_time.png'\nset logscale y\nset ylabel 'median step (ms)'\n"
       << "set title 'tarsus crowd step time (60 Hz = 16.6 ms)'\n"
       << "plot " << plot_step << ", 16.6 with lines dashtype 2 title '60 Hz'\n"
       << "set output 'cost_per_creature.png'\nunset logscale y\nset ylabel 'µs per creature'\n"
       << "set title 'cost per creature'\nplot " << plot_cost << "\n"
       << "set output 'stages.png'\nunset logscale x\nset style data histograms\n"
       << "set style histogram rowstacked\nset style fill solid 0.8\nset boxwidth 0.7\n"
       << "set xtics rotate by -45\nunset logscale\n"
       << "set ylabel 'CPU µs per creature-step (all threads)'\n"
       << "set title 'stage breakdown per creature (LOD off; creatures x threads)'\n"
       << "plot 'stages.dat' using 2:xtic(1) title 'controller', '' using 3 title 'gait', "
       << "'' using 4 title 'planner', '' using 5 title 'pelvis', '' using 6 title 'IK'\n";
    if (Status st = writeFileAtomic(dir + "/bench.dat", data.str()); !st) return st;
    if (Status st = writeFileAtomic(dir + "/stages.dat", stages.str()); !st) return st;
    if (Status st = writeFileAtomic(dir + "/bench.gp", gp.str()); !st) return st;
    const std::string cmd = "cd '" + dir + "' && gnuplot bench.gp";
    if (std::system(cmd.c_str()) != 0)
        return Error{dir + ": gnuplot failed (is gnuplot installed?)"};
    return {};
}

}  // namespace

int main(int argc, char** argv) {
    const auto cli = parseCommandLine(argc, argv);
    if (const int status = apps::finishCli(cli); status >= 0) return status;
    Options o = cli.options;
    std::vector<int>& counts = o.counts;
    std::vector<int>& threads = o.threads;
    std::vector<bool>& lods = o.lods;
    std::vector<bool>& trajs = o.trajs;
    std::vector<loco::IkSolverKind>& iks = o.iks;
    const std::string& species = o.species;
    const float seconds = o.seconds;
    const float budget_s = o.budget_s;
    const uint64_t seed = o.seed;
    const bool quick = o.quick;
    const std::string& json_path = o.json_path;
    const std::string& csv_path = o.csv_path;
    const std::string& plot_dir = o.plot_dir;
    auto assets = scene::findAssetsDir(o.assets_dir);
    if (!assets) {
        std::fprintf(stderr, "tarsus-bench: %s\n", assets.error().c_str());
        return 2;
    }
    const bool full_sweep =
        counts.empty() && threads.empty() && lods.empty() && trajs.empty() && iks.empty();

    std::vector<BenchConfig> configs;
    auto base = [&](int n, int t, bool lod) {
        BenchConfig c;
        c.creatures = n;
        c.threads = t;
        c.lod = lod;
        c.species = species;
        c.seconds = seconds;
        c.seed = seed;
        c.max_wall_seconds = budget_s;
        c.max_warmup_wall_seconds = budget_s > 0.0f ? std::max(1.0f, 0.2f * budget_s) : 0.0f;
        if (!o.spawns.empty()) {
            c.species.clear();
            for (const apps::SpawnArg& a : o.spawns) {
                c.species += (c.species.empty() ? "" : "+") + a.name;
                c.mix.emplace_back(a.name, std::max(1, a.count));
            }
        }
        return c;
    };
    if (quick) {
        for (int n : counts.empty() ? std::vector<int>{10, 100, 1000} : counts)
            for (int t : threads.empty() ? std::vector<int>{1, 2} : threads) {
                BenchConfig c = base(n, t, false);
                c.seconds = 0.5f;
                c.warmup_seconds = 0.2f;
                c.max_wall_seconds = 5.0f;
                c.max_warmup_wall_seconds = 2.0f;
                configs.push_back(c);
            }
        // And LOD on, at the largest size asked for (1,000 by default).
        const int lod_n = counts.empty() ? 1000 : *std::max_element(counts.begin(), counts.end());
        BenchConfig c = base(lod_n, 2, true);
        c.seconds = 0.5f;
        c.warmup_seconds = 0.2f;
        c.max_wall_seconds = 5.0f;
        c.max_warmup_wall_seconds = 2.0f;
        configs.push_back(c);
    } else {
        if (counts.empty()) counts = {1, 10, 100, 1000, 10000, 100000};
        if (threads.empty()) threads = {1, 2};
        if (lods.empty()) lods = {false, true};
        if (trajs.empty()) trajs = {true};
        if (iks.empty()) iks = {loco::IkSolverKind::kConstrainedFabrik};
        for (int n : counts)
            for (int t : threads)
                for (bool lod : lods)
                    for (bool tr : trajs)
                        for (auto ik : iks) {
                            BenchConfig c = base(n, t, lod);
                            c.trajectories = tr;
                            c.ik = ik;
                            configs.push_back(c);
                        }
        if (full_sweep) {
            // The feature costs, at 10,000 creatures on 2 threads, LOD off.
            for (bool tr : {false}) {
                BenchConfig c = base(10000, 2, false);
                c.trajectories = tr;
                configs.push_back(c);
            }
            for (auto ik :
                 {loco::IkSolverKind::kUnconstrainedFabrik, loco::IkSolverKind::kTwoBone}) {
                BenchConfig c = base(10000, 2, false);
                c.ik = ik;
                configs.push_back(c);
            }
            BenchConfig m = base(10000, 2, false);
            m.species = "mixed";
            m.mix.clear();
            configs.push_back(m);
        }
    }

    std::printf("tarsus-bench on %s\n", machineDescription().c_str());
    std::printf("%9s %3s %-4s %-10s %-5s %-21s %10s %10s %9s %8s %8s %8s %6s %5s\n", "creatures",
                "thr", "lod", "species", "traj", "ik", "median_ms", "p95_ms", "us/creat", "rays",
                "slide_mm", "ikerr99", "nan", "steps");
    std::vector<BenchResult> results;
    Stopwatch sweep_wall;
    // Progress only on a terminal: in a log or a pipe, stderr holds just the error line.
    const bool tty = ::isatty(2);
    for (size_t i = 0; i < configs.size(); ++i) {
        const BenchConfig& c = configs[i];
        if (tty) {
            std::fprintf(stderr, "[%zu/%zu] %d %s, %d thread(s), LOD %s ...\r", i + 1,
                         configs.size(), c.creatures, c.species.c_str(), c.threads,
                         c.lod ? "on" : "off");
            std::fflush(stderr);
        }
        auto r = runBench(c, *assets);
        if (tty) std::fprintf(stderr, "\r%*s\r", 70, "");
        if (!r) {
            std::fprintf(stderr, "tarsus-bench: %s\n", r.error().c_str());
            return 2;
        }
        printRow(*r);
        std::fflush(stdout);
        results.push_back(std::move(r).value());
    }
    std::printf("%zu configurations in %.0f s\n", results.size(), sweep_wall.elapsedS());

    if (!json_path.empty()) {
        nlohmann::json j;
        j["machine"] = machineDescription();
        j["runs"] = nlohmann::json::array();
        for (const auto& r : results) j["runs"].push_back(toJson(r));
        if (Status st = writeFileAtomic(json_path, j.dump(2) + "\n"); !st) {
            std::fprintf(stderr, "tarsus-bench: %s\n", st.error().c_str());
            return 1;
        }
    }
    if (!csv_path.empty()) {
        std::string csv = csvHeader();
        for (const auto& r : results) csv += csvRow(r);
        if (Status st = writeFileAtomic(csv_path, csv); !st) {
            std::fprintf(stderr, "tarsus-bench: %s\n", st.error().c_str());
            return 1;
        }
    }
    if (!plot_dir.empty()) {
        if (Status st = writePlots(plot_dir, results); !st) {
            std::fprintf(stderr, "tarsus-bench: %s\n", st.error().c_str());
            return 1;
        }
    }
    return 0;
}
