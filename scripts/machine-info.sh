#!/usr/bin/env bash
# Prints a description of this machine, committed beside benchmark results.
echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')"
echo "cores: $(nproc)"
echo "memory: $(free -g | awk '/Mem:/{print $2}') GiB"
echo "os: $(. /etc/os-release && echo "$PRETTY_NAME")"
echo "compiler: $(c++ --version | head -1)"
echo "flags: $(grep -o -m1 'avx512f\|avx2' /proc/cpuinfo | head -1)"
