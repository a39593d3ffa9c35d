//! Property tests: random bytes and mutated real files (bit flips, truncation, insertions)
//! never panic any reader; whatever is accepted is a valid mesh.

use proptest::prelude::*;
use tessera_io::{read_bytes, read_obj, read_off, read_ply, read_stl};

use crate::common::corpus;

/// Small corpus files of every format (big ones would make each case slow).
const SEEDS: [&str; 8] = [
    "HalfDonut-binary.stl",
    "HalfDonut-ascii.stl",
    "thingi10k-68247.stl",
    "soup.stl",
    "fuze.obj",
    "quadknot.obj",
    "bunny.ply",
    "elephant-with-holes.off",
];

fn seeds() -> Vec<Vec<u8>> {
    let mut v: Vec<Vec<u8>> = SEEDS
        .iter()
        .map(|n| std::fs::read(corpus(n)).expect("corpus"))
        .collect();
    // A small binary PLY written by us (the corpus one is 20 MB).
    let mut ply = Vec::new();
    tessera_io::write_ply(&mut ply, &crate::common::tetra(), false).expect("ply");
    v.push(ply);
    v
}

fn all_readers(b: &[u8]) {
    for l in [
        read_bytes(b, "x.stl"),
        read_bytes(b, "x"),
        read_stl(b, false),
        read_stl(b, true),
        read_obj(b),
        read_off(b),
        read_ply(b),
    ]
    .into_iter()
    .flatten()
    {
        assert!(l.mesh.validate().is_ok());
        assert!(!l.mesh.triangles.is_empty());
        assert_eq!(l.input_triangles, l.mesh.triangles.len());
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Flip(usize, u8),
    Truncate(usize),
    Insert(usize, Vec<u8>),
    Overwrite(usize, Vec<u8>),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(i, b)| Mutation::Flip(i, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(i, v)| Mutation::Insert(i, v)),
        (
            any::<usize>(),
            prop::collection::vec(
                prop_oneof![
                    Just(b'-'),
                    Just(b'9'),
                    Just(b' '),
                    Just(b'\n'),
                    Just(0xff),
                    Just(0),
                    any::<u8>()
                ],
                1..8
            )
        )
            .prop_map(|(i, v)| Mutation::Overwrite(i, v)),
    ]
}

fn apply(mut b: Vec<u8>, muts: &[Mutation]) -> Vec<u8> {
    for m in muts {
        if b.is_empty() {
            break;
        }
        match m {
            Mutation::Flip(i, bit) => {
                let i = i % b.len();
                b[i] ^= 1 << bit;
            }
            Mutation::Truncate(i) => b.truncate(i % b.len()),
            Mutation::Insert(i, v) => {
                let i = i % (b.len() + 1);
                b.splice(i..i, v.iter().copied());
            }
            Mutation::Overwrite(i, v) => {
                let i = i % b.len();
                for (k, &x) in v.iter().enumerate() {
                    if let Some(slot) = b.get_mut(i + k) {
                        *slot = x;
                    }
                }
            }
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn random_bytes_never_panic(b in prop::collection::vec(any::<u8>(), 0..400)) {
        all_readers(&b);
    }

    #[test]
    fn random_text_never_panics(s in "[ -~\n\r\t]{0,300}", prefix in prop_oneof![
        Just(""), Just("solid x\n"), Just("ply\nformat ascii 1.0\n"), Just("OFF\n"), Just("v 1 2 3\n")
    ]) {
        all_readers(format!("{prefix}{s}").as_bytes());
    }

    #[test]
    #[cfg_attr(tessera_missing_corpus, ignore = "needs ../shared/corpus beside the repo (see tools/probe)")]
    fn mutated_corpus_files_never_panic(
        which in 0usize..SEEDS.len() + 1,
        muts in prop::collection::vec(mutation(), 1..4),
    ) {
        let seeds = seeds();
        let b = apply(seeds[which].clone(), &muts);
        all_readers(&b);
    }
}
