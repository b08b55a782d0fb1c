//! PNG figures (plotters); written by `hydroarm demo`.
