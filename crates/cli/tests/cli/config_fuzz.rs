//! The config parser under mutation, on the stable toolchain, in every test run: the paper
//! configuration and every shipped config, each mutated thousands of times by a seeded
//! generator (bytes changed, spans cut or repeated, TOML tokens inserted, lines swapped), must
//! each be accepted or refused with an input error (exit code 2 in the binary): never a panic,
//! never another kind of error.

use hmappo::settings::{InputError, PAPER_TOML, Settings};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Tokens that make mutations reach the parser's and the validator's corners.
const TOKENS: [&str; 22] = [
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    "{",
    "}",
    ",",
    ".",
    "\n",
    "#",
    "nan",
    "-inf",
    "1e309",
    "-1",
    "0",
    "true",
    "[scenario.fleet]",
    "[train.high]",
    "extends = \"paper.toml\"",
];

/// The shipped configs' texts, the paper configuration first.
fn seeds() -> Vec<String> {
    let mut out = vec![PAPER_TOML.to_string()];
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    for folder in [
        dir.clone(),
        dir.join("scenarios"),
        dir.join("scenarios/long"),
    ] {
        let mut files: Vec<_> = std::fs::read_dir(folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        out.extend(files.iter().map(|p| std::fs::read_to_string(p).unwrap()));
    }
    out
}

/// One random mutation of `bytes`.
fn mutate(bytes: &mut Vec<u8>, rng: &mut ChaCha8Rng) {
    let len = bytes.len().max(1);
    let at = rng.random_range(0..len).min(bytes.len());
    match rng.random_range(0..5) {
        0 if !bytes.is_empty() => {
            let i = at.min(bytes.len() - 1);
            bytes[i] = rng.random();
        }
        1 => {
            let end = (at + rng.random_range(1..64)).min(bytes.len());
            bytes.drain(at..end);
        }
        2 => {
            let end = (at + rng.random_range(1..64)).min(bytes.len());
            let span = bytes[at..end].to_vec();
            bytes.splice(at..at, span);
        }
        3 => {
            let token = TOKENS[rng.random_range(0..TOKENS.len())];
            bytes.splice(at..at, token.bytes());
        }
        _ => {
            let text = String::from_utf8_lossy(bytes).into_owned();
            let mut lines: Vec<&str> = text.lines().collect();
            if lines.len() > 1 {
                let (i, j) = (
                    rng.random_range(0..lines.len()),
                    rng.random_range(0..lines.len()),
                );
                lines.swap(i, j);
            }
            *bytes = lines.join("\n").into_bytes();
        }
    }
}

#[test]
fn mutated_configs_are_accepted_or_refused_as_input_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut accepted, mut refused) = (0, 0);
    for seed in seeds() {
        for _ in 0..400 {
            let mut bytes = seed.clone().into_bytes();
            for _ in 0..rng.random_range(1..=6) {
                mutate(&mut bytes, &mut rng);
            }
            let Ok(text) = String::from_utf8(bytes) else {
                continue;
            };
            match Settings::from_toml(&text, "mutated") {
                Ok(_) => accepted += 1,
                Err(e) => {
                    assert!(
                        e.chain().any(|c| c.downcast_ref::<InputError>().is_some()),
                        "not an input error: {e:#}\n--- input ---\n{text}"
                    );
                    refused += 1;
                }
            }
        }
    }
    assert!(
        accepted > 50 && refused > 1000,
        "{accepted} accepted, {refused} refused"
    );
}
