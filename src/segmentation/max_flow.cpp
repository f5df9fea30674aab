#include "clothsense/segmentation/max_flow.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>
#include <string>

#include "clothsense/core/error.hpp"

namespace clothsense::segmentation {

struct MaxFlowGraph::Impl {
  // GCGraph's in_source_segment is not const; keep the graph mutable behind the const accessor.
  mutable cv::detail::GCGraph<double> graph;
};

MaxFlowGraph::MaxFlowGraph(int node_count, int edge_count) : impl_(std::make_unique<Impl>()) {
  if (node_count < 0 || edge_count < 0)
    throw Error("MaxFlowGraph", "negative size: " + std::to_string(node_count) + " nodes, " +
                                    std::to_string(edge_count) + " edges");
  impl_->graph.create(static_cast<unsigned>(node_count), 2u * static_cast<unsigned>(edge_count));
}

MaxFlowGraph::~MaxFlowGraph() = default;

int MaxFlowGraph::add_node() {
  ++nodes_;
  return impl_->graph.addVtx();
}

int MaxFlowGraph::add_nodes(int count) {
  const int first = nodes_;
  for (int k = 0; k < count; ++k) add_node();
  return first;
}

void MaxFlowGraph::add_edge(int i, int j, double cap_ij, double cap_ji) {
  if (i < 0 || j < 0 || i >= nodes_ || j >= nodes_ || i == j)
    throw Error("MaxFlowGraph::add_edge", "bad nodes " + std::to_string(i) + ", " + std::to_string(j));
  if (!(cap_ij >= 0) || !(cap_ji >= 0)) throw Error("MaxFlowGraph::add_edge", "capacities must be >= 0");
  impl_->graph.addEdges(i, j, cap_ij, cap_ji);
}

void MaxFlowGraph::add_terminal_weights(int i, double source_cap, double sink_cap) {
  if (i < 0 || i >= nodes_) throw Error("MaxFlowGraph::add_terminal_weights", "bad node " + std::to_string(i));
  if (!(source_cap >= 0) || !(sink_cap >= 0))
    throw Error("MaxFlowGraph::add_terminal_weights", "capacities must be >= 0");
  impl_->graph.addTermWeights(i, source_cap, sink_cap);
}

double MaxFlowGraph::solve() {
  if (solved_) throw Error("MaxFlowGraph::solve", "called twice");
  solved_ = true;
  return impl_->graph.maxFlow();
}

bool MaxFlowGraph::in_source_segment(int i) const {
  if (!solved_) throw Error("MaxFlowGraph::in_source_segment", "solve() has not run");
  if (i < 0 || i >= nodes_) throw Error("MaxFlowGraph::in_source_segment", "bad node " + std::to_string(i));
  return impl_->graph.inSourceSegment(i);
}

}  // namespace clothsense::segmentation
