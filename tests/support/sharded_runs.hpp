#pragma once
// Scale-out tests of the experiments: the shards of a serial run's settings, and their merged folder.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "clothsense/core/task_pool.hpp"
#include "clothsense/experiments/context.hpp"
#include "support/test_paths.hpp"

namespace clothsense::test {

/// Runs `count` shards of an experiment (`run(context)`) with `serial`'s settings, each on `pool` into a fresh
/// folder of its own ("shard0", ...) and checked to write no report (`report_file`), then merges them into a fresh
/// folder ("merged"). Returns the merged folder's context, on `pool`, for the unsharded run there.
template <typename Run>
experiments::ExperimentContext shard_and_merge(const experiments::ExperimentContext& serial, int count,
                                               core::TaskPool& pool, const std::string& report_file, Run&& run) {
  std::vector<std::string> shards;
  for (int i = 0; i < count; ++i) {
    experiments::ExperimentContext shard = serial;
    shard.out_dir = fresh_temp_dir("shard" + std::to_string(i)).string();
    shard.pool = &pool;
    shard.shard_index = i;
    shard.shard_count = count;
    run(shard);
    EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(shard.out_dir) / report_file)) << "shard " << i;
    shards.push_back(shard.out_dir);
  }
  experiments::ExperimentContext merged = serial;
  merged.out_dir = fresh_temp_dir("merged").string();
  merged.pool = &pool;
  experiments::merge_experiment_shards(shards, merged.out_dir);
  return merged;
}

}  // namespace clothsense::test
