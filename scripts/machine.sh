# Sourced by the bench scripts: `machine_line` prints the CPU the figures were taken on (model,
# cores, the vector extensions that decide SIMD throughput, load). Figures taken on different
# CPUs are not comparable, ratios to a baseline from the same run are.
machine_line() {
  local model flags simd="" f
  model=$(grep -m1 '^model name' /proc/cpuinfo 2>/dev/null | cut -d: -f2- | sed 's/^ *//' || true)
  flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null || true)
  for f in avx512f avx2 fma; do
    if grep -qw "$f" <<<"$flags"; then simd+="${simd:+ }$f"; fi
  done
  echo "machine: ${model:-unknown CPU}, $(nproc) cores, ${simd:-no AVX2/AVX-512}; load $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown)"
}
