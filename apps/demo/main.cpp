// tarsus-demo: spawn spiders and insects on a terrain, drive them and tune their
// gaits live. With --frames N it runs N frames and exits (for tests and `make demo`
// without a display), writing the last one with --screenshot. The command line is
// parsed by demo_cli.cpp (no I/O there; fuzzed by fuzz-cli).
#include <tbb/global_control.h>

#include <cstdio>
#include <memory>
#include <thread>

#include "demo_app.h"

int main(int argc, char** argv) {
    const auto cli = tarsus::demo::parseCommandLine(argc, argv);
    if (const int status = tarsus::apps::finishCli(cli); status >= 0) return status;
    const tarsus::demo::DemoOptions& o = cli.options;

    std::unique_ptr<tbb::global_control> threads;
    if (o.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(o.threads));
    int exit_code = 1;
    auto app = tarsus::demo::DemoApp::create(o, &exit_code);
    if (!app) {
        std::fprintf(stderr, "tarsus-demo: %s\n", app.error().c_str());
        return exit_code;
    }
    tarsus::Status st = (*app)->run();
    if (!st) {
        std::fprintf(stderr, "tarsus-demo: %s\n", st.error().c_str());
        return 1;
    }
    if (!o.screenshot.empty())
        std::printf("tarsus-demo: screenshot written to %s\n", o.screenshot.c_str());
    return 0;
}
