//! The proptest configuration every property test uses: a fixed RNG seed,
//! so a run (CI's included) tries the same cases every time and cannot turn
//! red on a case nobody has seen. The saved regression seeds
//! (`proptest-regressions/`) still run first.
//!
//! To explore new cases, set `SHELLPRINT_PROPTEST_SEED`: a number picks
//! that seed, `random` a fresh one each run (proptest prints the failing
//! case and saves it to `proptest-regressions/`; commit it). proptest's
//! own `PROPTEST_RNG_SEED` is honoured as well, and `PROPTEST_CASES`
//! overrides the number of cases.
//!
//! Compiled into the library's tests and, by path, into the integration tests.

use proptest::test_runner::{Config, RngSeed};

/// The seed used when no environment variable asks for another.
pub const DEFAULT_SEED: u64 = 0x5e11_9417;
/// The environment variable that picks another seed, or `random`.
pub const SEED_VAR: &str = "SHELLPRINT_PROPTEST_SEED";

/// `cases` cases (unless `PROPTEST_CASES` says otherwise) from the seed
/// chosen as the module docs say.
pub fn config(cases: u32) -> Config {
    let base = Config::default();
    let cases = if std::env::var_os("PROPTEST_CASES").is_some() {
        base.cases
    } else {
        cases
    };
    Config {
        cases,
        rng_seed: seed(
            std::env::var(SEED_VAR).ok().as_deref(),
            std::env::var_os("PROPTEST_RNG_SEED").map(|_| base.rng_seed),
        ),
        ..base
    }
}

/// The seed for `SHELLPRINT_PROPTEST_SEED = var`, given proptest's own
/// choice when `PROPTEST_RNG_SEED` is set.
fn seed(var: Option<&str>, proptest_own: Option<RngSeed>) -> RngSeed {
    match var.map(str::trim) {
        Some("random") => RngSeed::Random,
        Some(v) => match v.parse() {
            Ok(n) => RngSeed::Fixed(n),
            Err(_) => panic!("{SEED_VAR}={v:?}: expected a number or `random`"),
        },
        None => proptest_own.unwrap_or(RngSeed::Fixed(DEFAULT_SEED)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_unless_asked() {
        assert_eq!(seed(None, None), RngSeed::Fixed(DEFAULT_SEED));
        assert_eq!(seed(Some("42"), None), RngSeed::Fixed(42));
        assert_eq!(seed(Some("random"), None), RngSeed::Random);
        assert_eq!(seed(None, Some(RngSeed::Fixed(7))), RngSeed::Fixed(7));
        assert_eq!(seed(Some("9"), Some(RngSeed::Fixed(7))), RngSeed::Fixed(9));
    }
}
