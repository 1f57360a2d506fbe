//! The results' data, below the pages and the figures that show it: the documents that `hmappo
//! eval`, `sweep` and `tradeoff` write, as they are read back ([`documents`]), the comparison
//! across the scenarios of a sweep ([`comparison`]), the long-horizon comparison
//! ([`long_horizon`]) and the fleet's charge over the slots ([`charge`]), a sweep over budgets
//! ([`budget`]) and markdown tables ([`table`]). The results pages (`crate::results`), the
//! figures (`crate::plot`) and the commands use them.

pub mod budget;
pub mod charge;
pub mod comparison;
pub mod documents;
pub mod long_horizon;
pub mod table;
