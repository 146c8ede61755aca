//! The shared library every FMU ships is the FMU and nothing else:
//! - the root package's normal dependency graph (what links into the .so) holds none of the
//!   host's, packer's or command line's crates (`cargo metadata`);
//! - each packed FMU binary exports exactly the 34 functions of FMI 2.0 Co-Simulation
//!   (`abi::FUNCTION_NAMES`; tests/python/test_c_header.py checks the header against the
//!   standard's own `fmi2Functions.h`) and needs nothing beyond the C runtime: its DT_NEEDED
//!   entries are libc, libm, libgcc_s and the dynamic loader, every symbol it imports comes
//!   from glibc or libgcc (versioned, or one of the C runtime's weak hooks), and none is the
//!   dynamic loader's API (binutils' readelf/nm).

mod common;

use serde::Deserialize;
use std::collections::{BTreeSet, HashMap};
use std::process::Command;
use suspension_fmu::abi::FUNCTION_NAMES;
use suspension_fmu_host::Fmu;

/// The crates of the host package that must never reach the shared library.
const HOST_ONLY: [&str; 5] = [
    "suspension-fmu-host",
    "clap",
    "indicatif",
    "libloading",
    "zip",
];

#[derive(Deserialize)]
struct Metadata {
    packages: Vec<Package>,
    resolve: Resolve,
}

#[derive(Deserialize)]
struct Package {
    id: String,
    name: String,
}

#[derive(Deserialize)]
struct Resolve {
    nodes: Vec<Node>,
}

#[derive(Deserialize)]
struct Node {
    id: String,
    deps: Vec<NodeDep>,
}

#[derive(Deserialize)]
struct NodeDep {
    pkg: String,
    dep_kinds: Vec<DepKind>,
}

#[derive(Deserialize)]
struct DepKind {
    /// `null` for a normal dependency, "dev" or "build" otherwise.
    kind: Option<String>,
}

fn cargo(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO"))
        .args(args)
        .current_dir(common::repo_root())
        .output()
        .expect("run cargo");
    assert!(
        output.status.success(),
        "cargo {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8 output")
}

fn metadata() -> Metadata {
    let version = cargo(&["-vV"]);
    let host = version
        .lines()
        .find_map(|l| l.strip_prefix("host: "))
        .expect("`cargo -vV` names the host triple");
    let json = cargo(&[
        "metadata",
        "--format-version",
        "1",
        "--filter-platform",
        host,
    ]);
    serde_json::from_str(&json).expect("cargo metadata JSON")
}

/// The names of every package `package` links: its normal dependencies, transitively.
fn linked_packages(metadata: &Metadata, package: &str) -> BTreeSet<String> {
    let names: HashMap<&str, &str> = metadata
        .packages
        .iter()
        .map(|p| (p.id.as_str(), p.name.as_str()))
        .collect();
    let nodes: HashMap<&str, &Node> = metadata
        .resolve
        .nodes
        .iter()
        .map(|n| (n.id.as_str(), n))
        .collect();
    let root = metadata
        .packages
        .iter()
        .find(|p| p.name == package)
        .unwrap_or_else(|| panic!("no package {package}"));
    let mut seen = BTreeSet::new();
    let mut todo = vec![root.id.as_str()];
    while let Some(id) = todo.pop() {
        for dep in &nodes[id].deps {
            let normal = dep.dep_kinds.iter().any(|k| k.kind.is_none());
            if normal && seen.insert(names[dep.pkg.as_str()].to_string()) {
                todo.push(dep.pkg.as_str());
            }
        }
    }
    seen
}

#[test]
fn the_fmu_library_links_none_of_the_host_crates() {
    let metadata = metadata();
    let library = linked_packages(&metadata, "suspension-fmu");
    assert!(
        library.contains("nalgebra") && library.contains("quick-xml"),
        "the walk finds the library's own dependencies: {library:?}"
    );
    let leaked: Vec<&str> = HOST_ONLY
        .into_iter()
        .filter(|c| library.contains(*c))
        .collect();
    assert!(
        leaked.is_empty(),
        "suspension-fmu links {leaked:?} (all it links: {library:?})"
    );
    // The same walk sees them from the host, so the check above can fail.
    let host = linked_packages(&metadata, "suspension-fmu-host");
    for name in &HOST_ONLY[1..] {
        assert!(host.contains(*name), "{name} not found from the host");
    }
}

/// The libraries of the C runtime (DT_NEEDED names).
fn is_c_runtime(library: &str) -> bool {
    ["libc.so.6", "libm.so.6", "libgcc_s.so.1"].contains(&library)
        || library.starts_with("ld-linux")
}

/// The dynamic loader's API: what a host (libloading) needs and an FMU must not.
const LOADER_API: [&str; 5] = ["dlopen", "dlmopen", "dlsym", "dlvsym", "dlclose"];

/// Runs a binutils tool on `binary` (test.sh installs binutils).
fn binutils(tool: &str, args: &[&str], binary: &std::path::Path) -> String {
    let output = Command::new(tool)
        .args(args)
        .arg(binary)
        .output()
        .unwrap_or_else(|e| panic!("{tool} (binutils) must be installed: {e}"));
    assert!(
        output.status.success(),
        "{tool} {args:?} {}: {}",
        binary.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("UTF-8 output")
}

/// `nm -D` lines as (type letter, name, version) of the symbols `filter` selects.
fn dynamic_symbols(binary: &std::path::Path, filter: &str) -> Vec<(String, String, String)> {
    binutils("nm", &["-D", filter], binary)
        .lines()
        .filter_map(|line| {
            let mut fields = line.split_whitespace().rev();
            let symbol = fields.next()?;
            let kind = fields.next()?;
            let (name, version) = symbol.split_once('@').unwrap_or((symbol, ""));
            Some((
                kind.to_string(),
                name.to_string(),
                version.trim_start_matches('@').to_string(),
            ))
        })
        .collect()
}

#[test]
fn each_fmu_binary_exports_the_fmi2_api_and_needs_only_the_c_runtime() {
    for path in common::fmu_paths() {
        let fmu = Fmu::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let identifier = fmu.description().model_identifier().unwrap().to_string();
        let binary = fmu
            .extracted_dir()
            .join("binaries/linux64")
            .join(format!("{identifier}.so"));

        let exported: BTreeSet<String> = dynamic_symbols(&binary, "--defined-only")
            .into_iter()
            .map(|(_, name, _)| name)
            .collect();
        let expected: BTreeSet<String> = FUNCTION_NAMES.iter().map(|f| f.to_string()).collect();
        assert_eq!(exported, expected, "{identifier}.so: exported symbols");

        let dynamic = binutils("readelf", &["-d", "-W"], &binary);
        let needed: Vec<&str> = dynamic
            .lines()
            .filter(|l| l.contains("(NEEDED)"))
            .filter_map(|l| l.split('[').nth(1)?.split(']').next())
            .collect();
        assert!(needed.contains(&"libc.so.6"), "{identifier}.so: {needed:?}");
        let foreign: Vec<&&str> = needed.iter().filter(|l| !is_c_runtime(l)).collect();
        assert!(
            foreign.is_empty(),
            "{identifier}.so needs {foreign:?} beyond the C runtime"
        );

        let imported = dynamic_symbols(&binary, "--undefined-only");
        assert!(!imported.is_empty(), "{identifier}.so imports nothing?");
        for (kind, name, version) in &imported {
            let from_runtime = version.starts_with("GLIBC_") || version.starts_with("GCC_");
            let weak_hook = version.is_empty() && matches!(kind.as_str(), "w" | "v");
            assert!(
                from_runtime || weak_hook,
                "{identifier}.so imports {name} ({kind} {version:?}), not from glibc or libgcc"
            );
            assert!(
                !LOADER_API.contains(&name.as_str()),
                "{identifier}.so imports the loader's {name}"
            );
        }
    }
}
