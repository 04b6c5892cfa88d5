# explore bench --backend slurm through a real single-node Slurm started on this
# machine (local-cluster.sh). Needs root; skipped (exit 77) otherwise. One cluster
# test at a time: each starts its own daemons.
add_test(NAME slurm.bench
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_bench_slurm.sh
    $<TARGET_FILE:explore_cli> ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(slurm.bench PROPERTIES
  TIMEOUT 600 LABELS slurm SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm_cluster)
