//! comb's integration tests, one binary (ripgrep style): modules under tests/suite/.

mod suite;
