//! The fuzz targets' checks on stable, as a short deterministic fuzz run.
//!
//! `fuzz/src/checks.rs` (and `navmesh_check.rs`) is the body of every
//! cargo-fuzz target (`fuzz_targets/NAME.rs` only calls `checks::NAME`);
//! this test includes the same files and runs each check over the target's
//! seed inputs (`fuzz_inputs/seeds.rs`: the shared edge cases, our
//! profiles, forbidden lists and scenes, saved octrees written here,
//! hand-made API inputs), seeded mutations of them
//! (bit flips, byte writes, insertions, deletions, truncations, copied runs,
//! odd little-endian words and numbers; edits of a glTF's parsed JSON; a
//! saved octree's body, resealed by the check's own mode) and every file
//! in `fuzz/regressions/NAME/`.
//! An input that panics is written out (its path is in the message) so
//! that it can be kept in `fuzz/regressions/NAME/`; an input slower than
//! `libFuzzer`'s `-timeout=10` of the CI smoke run fails too.
//! `FUZZ_SEEDS_TO=DIR` also writes each target's seeds into `DIR/NAME/`
//! (`FUZZ_SEEDS_TO=fuzz/corpus` gives `fuzz/run_all.sh` a start).

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use tests::SplitMix64;

#[path = "../../fuzz/src/checks.rs"]
mod checks;
#[path = "../../fuzz/src/edits_check.rs"]
mod edits_check;
#[path = "../../fuzz/src/navmesh_check.rs"]
mod navmesh_check;
#[path = "fuzz_inputs/seeds.rs"]
mod seeds;

use seeds::{
    flight_api_seeds, forbidden_seeds, navmesh_api_seeds, profiles_seeds, saved_octree_seeds,
    scene_edits_seeds, scene_gltf_seeds, scene_obj_seeds, surface_api_seeds,
};

/// Mutations a target runs in all, spread over its seeds: 300, or
/// `MUTATION_ROUNDS` for a longer search (as in `edge_cases.rs`).
fn mutations() -> usize {
    std::env::var("MUTATION_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(300)
}

/// Seeds above this size get [`LARGE_SEED_MUTATIONS`] each (a mutated
/// megabyte scene costs what a hundred small inputs do).
const LARGE_SEED: usize = 64 << 10;
/// Mutations of each large seed.
const LARGE_SEED_MUTATIONS: usize = 4;
/// The CI smoke run's `libFuzzer` `-timeout=10`: both findings of the long
/// runs so far were inputs this slow.
const SLOW_INPUT: Duration = Duration::from_secs(10);

/// One input of a target, with a name for messages.
struct Input {
    label: String,
    bytes: Vec<u8>,
}

impl Input {
    fn new(label: impl Into<String>, bytes: impl Into<Vec<u8>>) -> Self {
        Self {
            label: label.into(),
            bytes: bytes.into(),
        }
    }
}

/// How mutations see a seed.
#[derive(Clone, Copy, PartialEq)]
enum Framing {
    /// The bytes as they are.
    Raw,
    /// Half of the mutations of a glTF document change its parsed JSON
    /// (numbers, array elements, keys) and write it again, in a GLB with
    /// correct lengths for a GLB, so they reach the document walk and the
    /// accessor reads instead of stopping at JSON syntax or the container.
    Gltf,
}

/// Mutation `k` of `seed`.
fn mutated(framing: Framing, k: usize, seed: &[u8], rng: &mut SplitMix64) -> Vec<u8> {
    if k % 2 == 1 {
        match framing {
            Framing::Raw => {}
            Framing::Gltf => {
                let (json, bin) = glb_chunks(seed).map_or((seed, None), |(j, b)| (j, Some(b)));
                if let Ok(mut doc) = serde_json::from_slice::<serde_json::Value>(json) {
                    for _ in 0..=rng.below(3) {
                        mutate_json(rng, &mut doc);
                    }
                    let json = serde_json::to_vec(&doc).expect("JSON serialises");
                    return match bin {
                        Some(bin) => glb_from_chunks(&json, bin),
                        None => json,
                    };
                }
            }
        }
    }
    let mut bytes = seed.to_vec();
    mutate_stacked(rng, &mut bytes);
    bytes
}

/// Runs `check` over the target's regression files, `seeds` and
/// [`mutations`] mutations of them, prints the counts, and fails naming
/// every input that panicked or ran too long.
fn run_target(name: &str, check: fn(&[u8]), seeds: &[Input], framing: Framing) {
    assert!(!seeds.is_empty(), "{name}: no seeds");
    let started = Instant::now();
    let mut runner = Runner {
        name,
        check,
        runs: 0,
        slowest: (Duration::ZERO, String::new()),
        failures: Vec::new(),
    };
    if let Some(corpus) = std::env::var_os("FUZZ_SEEDS_TO") {
        let corpus = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(corpus);
        write_seeds(&corpus.join(name), seeds);
    }
    let regressions = regression_inputs(name);
    for input in regressions.iter().chain(seeds) {
        runner.run(&input.label, &input.bytes);
    }
    let mut rng = SplitMix64(
        name.bytes()
            .fold(0x5eed, |h, b| h.wrapping_mul(31) ^ u64::from(b)),
    );
    let plan = mutation_plan(seeds, mutations());
    for (k, &i) in plan.iter().enumerate() {
        let seed = &seeds[i];
        let bytes = mutated(framing, k, &seed.bytes, &mut rng);
        runner.run(&format!("{} mutation {k}", seed.label), &bytes);
    }
    eprintln!(
        "{name}: {} inputs ({} regressions, {} seeds, {} mutations) in {:.2} s; slowest {:.1} ms ({})",
        runner.runs,
        regressions.len(),
        seeds.len(),
        plan.len(),
        started.elapsed().as_secs_f64(),
        runner.slowest.0.as_secs_f64() * 1e3,
        runner.slowest.1,
    );
    let failures = &runner.failures;
    assert!(
        failures.is_empty(),
        "{name}: {} of {} inputs failed; keep new ones in fuzz/regressions/{name}/:\n{}",
        failures.len(),
        runner.runs,
        failures[..failures.len().min(10)].join("\n")
    );
}

/// Which seed each of `total` mutations starts from:
/// [`LARGE_SEED_MUTATIONS`] for each large seed, the rest round-robin over
/// the small ones.
fn mutation_plan(seeds: &[Input], total: usize) -> Vec<usize> {
    let (large, small): (Vec<usize>, Vec<usize>) =
        (0..seeds.len()).partition(|&i| seeds[i].bytes.len() > LARGE_SEED);
    let mut plan: Vec<usize> = large
        .iter()
        .flat_map(|&i| [i; LARGE_SEED_MUTATIONS])
        .collect();
    let pool = if small.is_empty() { &large } else { &small };
    let rest = total.saturating_sub(plan.len());
    plan.extend((0..rest).map(|k| pool[k % pool.len()]));
    plan
}

struct Runner<'a> {
    name: &'a str,
    check: fn(&[u8]),
    runs: usize,
    slowest: (Duration, String),
    /// A line for each failed input.
    failures: Vec<String>,
}

impl Runner<'_> {
    /// One input: one that panics or runs too long is written out and
    /// listed in `failures`.
    fn run(&mut self, label: &str, bytes: &[u8]) {
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| (self.check)(bytes)));
        let took = start.elapsed();
        self.runs += 1;
        if took > self.slowest.0 {
            self.slowest = (took, label.to_owned());
        }
        let failure = match outcome {
            Err(_) => "panicked",
            Ok(()) if took > SLOW_INPUT => "ran over 10 s",
            Ok(()) => return,
        };
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzz_inputs");
        std::fs::create_dir_all(&dir).expect("create the crash folder");
        let path = dir.join(format!("crash-{}-{}", self.name, self.runs));
        std::fs::write(&path, bytes).expect("write the crash input");
        self.failures.push(format!(
            "  {label} {failure} ({:.1} s), written to {}",
            took.as_secs_f64(),
            path.display()
        ));
    }
}

/// Writes the seeds into a `libFuzzer` corpus folder (`FUZZ_SEEDS_TO=DIR`
/// fills `DIR/NAME/`, a relative `DIR` from the project root, for example
/// `fuzz/corpus` for `run_all.sh`).
fn write_seeds(dir: &Path, seeds: &[Input]) {
    std::fs::create_dir_all(dir).expect("create the corpus folder");
    for (i, seed) in seeds.iter().enumerate() {
        std::fs::write(dir.join(format!("seed-{i:02}")), &seed.bytes).expect("write a seed");
    }
}

/// The files of `fuzz/regressions/NAME/`, sorted.
fn regression_inputs(name: &str) -> Vec<Input> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions")
        .join(name);
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return Vec::new();
    };
    let mut paths: Vec<PathBuf> = entries
        .map(|e| e.expect("list the regression folder").path())
        .filter(|p| p.is_file())
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).expect("read a regression input");
            let file = p.file_name().unwrap_or_default().to_string_lossy();
            Input::new(format!("regression {name}/{file}"), bytes)
        })
        .collect()
}

// ---- mutations ----

/// Bytes that matter to the text formats and to lengths and counts.
const SPECIAL: &[u8] = b"\0\x01\x7f\x80\xff\n\r\t \"#*?[]{}=,.:-+e09";

/// Little-endian words that matter to binary formats: lengths, counts,
/// indices, and `f32` NaN, infinity, 1e30, -1 and negative zero.
const WORDS: [u32; 10] = [
    0,
    1,
    0xFFFF,
    0x7FFF_FFFF,
    0x8000_0000,
    0xFFFF_FFFF,
    0x7FC0_0000,
    0x7F80_0000,
    0x7149_F2CA,
    0xBF80_0000,
];

/// Numbers a text format may not expect.
const ODD_NUMBERS: [&str; 14] = [
    "0",
    "-1",
    "-0",
    "1e30",
    "-1e30",
    "1e-30",
    "3.5e38",
    "1e-45",
    "65535",
    "65536",
    "4294967295",
    "4294967296",
    "9223372036854775807",
    "nan",
];

/// One change of a parsed JSON document at a random value: a number made
/// odd, an array element dropped or repeated, a key dropped, a string cut.
fn mutate_json(rng: &mut SplitMix64, doc: &mut serde_json::Value) {
    fn count(v: &serde_json::Value) -> usize {
        1 + match v {
            serde_json::Value::Array(a) => a.iter().map(count).sum(),
            serde_json::Value::Object(o) => o.values().map(count).sum(),
            _ => 0,
        }
    }
    /// The `n`-th value in pre-order.
    fn nth<'a>(v: &'a mut serde_json::Value, n: &mut usize) -> Option<&'a mut serde_json::Value> {
        if *n == 0 {
            return Some(v);
        }
        *n -= 1;
        let children: Vec<&mut serde_json::Value> = match v {
            serde_json::Value::Array(a) => a.iter_mut().collect(),
            serde_json::Value::Object(o) => o.values_mut().collect(),
            _ => return None,
        };
        children.into_iter().find_map(|c| nth(c, n))
    }
    let mut n = rng.below(count(doc));
    let Some(v) = nth(doc, &mut n) else { return };
    match v {
        serde_json::Value::Number(x) => {
            let x = x.as_f64().unwrap_or(0.0);
            let odd = [
                0.0,
                -1.0,
                1.0,
                255.0,
                65535.0,
                4_294_967_295.0,
                1e30,
                -1e30,
                1e-30,
            ];
            *v = match rng.below(4) {
                0 => (x + 1.0).into(),
                1 => (x * 2.0).into(),
                _ => odd[rng.below(odd.len())].into(),
            };
            // Whole numbers stay integers (indices, counts, offsets).
            if let Some(f) = v.as_f64()
                && f.fract() == 0.0
                && f.abs() < 1e19
            {
                *v = if f < 0.0 {
                    (f as i64).into()
                } else {
                    (f as u64).into()
                };
            }
        }
        serde_json::Value::Array(a) if !a.is_empty() => {
            let i = rng.below(a.len());
            if rng.below(2) == 0 {
                a.remove(i);
            } else {
                let e = a[i].clone();
                a.insert(rng.below(a.len() + 1), e);
            }
        }
        serde_json::Value::Object(o) if !o.is_empty() => {
            let key = o.keys().nth(rng.below(o.len())).expect("a key").clone();
            o.remove(&key);
        }
        serde_json::Value::String(t) => {
            let at = rng.below(t.len() + 1);
            t.truncate(if t.is_char_boundary(at) { at } else { 0 });
        }
        other => *other = serde_json::Value::Null,
    }
}

/// One to three stacked mutations, as in a `libFuzzer` mutation sequence.
fn mutate_stacked(rng: &mut SplitMix64, bytes: &mut Vec<u8>) {
    for _ in 0..=rng.below(3) {
        mutate(rng, bytes);
    }
}

/// One random change of a byte string.
fn mutate(rng: &mut SplitMix64, bytes: &mut Vec<u8>) {
    let len = bytes.len();
    match rng.below(9) {
        0 if len > 0 => {
            for _ in 0..=rng.below(4) {
                let at = rng.below(len);
                bytes[at] ^= 1 << rng.below(8);
            }
        }
        1 if len > 0 => {
            let at = rng.below(len);
            bytes[at] = if rng.below(2) == 0 {
                SPECIAL[rng.below(SPECIAL.len())]
            } else {
                rng.next_u64() as u8
            };
        }
        2 if len > 0 => {
            let at = rng.below(len);
            let n = 1 + rng.below(16.min(len - at));
            bytes.drain(at..at + n);
        }
        3 => bytes.truncate(rng.below(len + 1)),
        4 if len > 0 => {
            // A copied run, inserted elsewhere (repeated elements).
            let from = rng.below(len);
            let run = bytes[from..(from + 1 + rng.below(32)).min(len)].to_vec();
            let at = rng.below(len + 1);
            bytes.splice(at..at, run);
        }
        5 if len >= 4 => {
            // An odd word, at an aligned offset half of the time.
            let mut at = rng.below(len - 3);
            if rng.below(2) == 0 {
                at &= !3;
            }
            let w = WORDS[rng.below(WORDS.len())];
            bytes[at..at + 4].copy_from_slice(&w.to_le_bytes());
        }
        6 if bytes.iter().any(u8::is_ascii_digit) => {
            // A number in text replaced by an odd one: a run of digits (with
            // its sign and fraction) at a random digit.
            let digits: Vec<usize> = (0..len).filter(|&i| bytes[i].is_ascii_digit()).collect();
            let at = digits[rng.below(digits.len())];
            let is_number = |b: u8| b.is_ascii_digit() || b"+-.eE".contains(&b);
            let start = (0..at)
                .rev()
                .take_while(|&i| is_number(bytes[i]))
                .last()
                .unwrap_or(at);
            let end = (at..len).find(|&i| !is_number(bytes[i])).unwrap_or(len);
            let number = ODD_NUMBERS[rng.below(ODD_NUMBERS.len())];
            bytes.splice(start..end, number.bytes());
        }
        _ => {
            // Insertion of 1 to 8 bytes, special or random.
            let at = rng.below(len + 1);
            let n = 1 + rng.below(8);
            let new: Vec<u8> = (0..n)
                .map(|_| {
                    if rng.below(2) == 0 {
                        SPECIAL[rng.below(SPECIAL.len())]
                    } else {
                        rng.next_u64() as u8
                    }
                })
                .collect();
            bytes.splice(at..at, new);
        }
    }
}

// ---- GLB containers ----

/// The JSON and binary chunks of a well-formed GLB (the binary empty
/// when there is none).
fn glb_chunks(file: &[u8]) -> Option<(&[u8], &[u8])> {
    let word = |at: usize| {
        let b = file.get(at..at + 4)?;
        Some(u32::from_le_bytes(b.try_into().ok()?) as usize)
    };
    if !file.starts_with(b"glTF") || word(8)? != file.len() {
        return None;
    }
    let json_len = word(12)?;
    let json = file.get(20..20 + json_len)?;
    let rest = &file[20 + json_len..];
    let bin = if rest.is_empty() {
        &[][..]
    } else {
        let bin_len = word(20 + json_len)?;
        rest.get(8..8 + bin_len)?
    };
    Some((json, bin))
}

/// A GLB around a JSON chunk (padded with spaces) and a binary chunk
/// (padded with zeros, left out when empty), as `tests::glb` writes one.
fn glb_from_chunks(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |bytes: &[u8], with: u8| {
        let mut v = bytes.to_vec();
        v.resize(bytes.len().next_multiple_of(4), with);
        v
    };
    let (json, bin) = (pad(json, b' '), pad(bin, 0));
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    if !bin.is_empty() {
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(b"BIN\0");
        out.extend(bin);
    }
    out
}

// ---- one test a target ----

#[test]
fn scene_gltf() {
    run_target(
        "scene_gltf",
        checks::scene_gltf,
        &scene_gltf_seeds(),
        Framing::Gltf,
    );
}

#[test]
fn scene_obj() {
    run_target(
        "scene_obj",
        checks::scene_obj,
        &scene_obj_seeds(),
        Framing::Raw,
    );
}

#[test]
fn forbidden() {
    run_target(
        "forbidden",
        checks::forbidden,
        &forbidden_seeds(),
        Framing::Raw,
    );
}

#[test]
fn profiles() {
    run_target(
        "profiles",
        checks::profiles,
        &profiles_seeds(),
        Framing::Raw,
    );
}

#[test]
fn scene_edits() {
    run_target(
        "scene_edits",
        edits_check::scene_edits,
        &scene_edits_seeds(),
        Framing::Raw,
    );
}

#[test]
fn saved_octree() {
    run_target(
        "saved_octree",
        checks::saved_octree,
        &saved_octree_seeds(),
        Framing::Raw,
    );
}

#[test]
fn flight_api() {
    run_target(
        "flight_api",
        checks::flight_api,
        &flight_api_seeds(),
        Framing::Raw,
    );
}

#[test]
fn navmesh_api() {
    run_target(
        "navmesh_api",
        navmesh_check::navmesh_api,
        &navmesh_api_seeds(),
        Framing::Raw,
    );
}

#[test]
fn surface_api() {
    run_target(
        "surface_api",
        checks::surface_api,
        &surface_api_seeds(),
        Framing::Raw,
    );
}
