#pragma once
/// \file max_flow.hpp
/// Minimum s-t cut / maximum flow on a sparse graph, the solver behind the graph-cut segmentation of
/// [Diss §5.4.1] ([Boykov04]: Boykov–Kolmogorov augmenting paths on two search trees).
///
/// The work is done by OpenCV's `cv::detail::GCGraph` (imgproc/detail/gcgraph.hpp, a Boykov–Kolmogorov
/// implementation under OpenCV's BSD-style licence); libmaxflow is GPL-3 and cannot be used with our
/// Apache-2.0 licence (DESIGN.md, "Dependencies"). This wrapper keeps that header out of our public API.

#include <memory>

namespace clothsense::segmentation {

/// A directed graph with capacities, a source and a sink. Build it (nodes, edges, terminal links),
/// call solve() once, then ask which side of the minimum cut each node is on.
class MaxFlowGraph {
 public:
  /// Reserves room for `node_count` nodes and `edge_count` undirected n-links (each is a pair of arcs).
  MaxFlowGraph(int node_count, int edge_count);
  ~MaxFlowGraph();
  MaxFlowGraph(const MaxFlowGraph&) = delete;
  MaxFlowGraph& operator=(const MaxFlowGraph&) = delete;

  /// Adds one node and returns its index (0, 1, 2, ...).
  int add_node();
  /// Adds `count` nodes; returns the index of the first.
  int add_nodes(int count);
  int node_count() const { return nodes_; }
  /// n-link between nodes i and j: capacity `cap_ij` from i to j and `cap_ji` back; both >= 0.
  void add_edge(int i, int j, double cap_ij, double cap_ji);
  /// t-links of node i: capacity from the source and to the sink; both >= 0. Cutting the source link
  /// is the cost of putting i on the sink side, and vice versa.
  void add_terminal_weights(int i, double source_cap, double sink_cap);
  /// Computes the maximum flow (= the capacity of the minimum cut). Call once.
  double solve();
  /// After solve(): true when node i is on the source side of the minimum cut.
  bool in_source_segment(int i) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int nodes_ = 0;
  bool solved_ = false;
};

}  // namespace clothsense::segmentation
