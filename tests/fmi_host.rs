//! The host itself: extraction (zip-slip), clean-up of the temporary directory, errors for
//! broken archives, variable lookup, and that every FMU exports all 34 functions.

mod common;

use common::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use suspension_fmu::abi::FUNCTION_NAMES;
use suspension_fmu_host::{Fmu, HostError};

/// A zip at `path` with these (name, content) entries.
fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for (name, content) in entries {
        zip.start_file(*name, options).unwrap();
        zip.write_all(content).unwrap();
    }
    zip.finish().unwrap();
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sfmu-host-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn zip_slip_entries_are_refused_and_nothing_escapes() {
    let dir = scratch("zip-slip");
    let xml = std::fs::read(repo_root().join("modelDescription/CvsaDamper.xml")).unwrap();
    for evil in [
        "../escaped.txt",
        "a/../../escaped.txt",
        "/tmp/escaped-absolute.txt",
    ] {
        let archive = dir.join("evil.fmu");
        write_zip(
            &archive,
            &[("modelDescription.xml", &xml), (evil, b"gotcha")],
        );
        match Fmu::open(&archive) {
            Err(HostError::Archive(message)) => assert!(message.contains("outside"), "{message}"),
            Err(other) => panic!("{evil}: wrong error {other}"),
            Ok(_) => panic!("{evil}: opened"),
        }
        assert!(!std::env::temp_dir().join("escaped.txt").exists(), "{evil}");
        assert!(!Path::new("/tmp/escaped-absolute.txt").exists(), "{evil}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn broken_archives_give_errors_not_panics() {
    let dir = scratch("broken");
    let xml = std::fs::read(repo_root().join("modelDescription/CvsaDamper.xml")).unwrap();
    let not_zip = dir.join("not-a-zip.fmu");
    std::fs::write(&not_zip, b"definitely not a zip").unwrap();
    assert!(matches!(Fmu::open(&not_zip), Err(HostError::Archive(_))));
    assert!(matches!(
        Fmu::open(dir.join("missing.fmu")),
        Err(HostError::Io { .. })
    ));
    let no_description = dir.join("no-description.fmu");
    write_zip(&no_description, &[("hello.txt", b"hi")]);
    assert!(matches!(
        Fmu::open(&no_description),
        Err(HostError::Io { .. })
    ));
    let bad_description = dir.join("bad-description.fmu");
    write_zip(
        &bad_description,
        &[("modelDescription.xml", b"<fmiModelDescription")],
    );
    assert!(Fmu::open(&bad_description).is_err());
    let no_binary = dir.join("no-binary.fmu");
    write_zip(&no_binary, &[("modelDescription.xml", &xml)]);
    assert!(matches!(Fmu::open(&no_binary), Err(HostError::Library(_))));
    let bad_binary = dir.join("bad-binary.fmu");
    write_zip(
        &bad_binary,
        &[
            ("modelDescription.xml", &xml),
            ("binaries/linux64/CvsaDamper.so", b"not an ELF file"),
        ],
    );
    assert!(matches!(Fmu::open(&bad_binary), Err(HostError::Library(_))));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_extracted_directory_lives_as_long_as_the_fmu_and_its_instances() {
    for path in fmu_paths() {
        let fmu = Fmu::open(path).unwrap();
        let dir = fmu.extracted_dir().to_path_buf();
        assert!(dir.join("modelDescription.xml").is_file());
        assert!(fmu.resource_uri().starts_with("file:///"));
        let instance = initialized(&fmu, "outlives");
        let (t0, h) = (start_time(&fmu), step_size(&fmu));
        drop(fmu);
        // The instance keeps the library (and its directory) alive.
        assert!(dir.exists());
        assert_ok(
            instance.do_step(t0, h, true),
            "a step after the Fmu is dropped",
        );
        drop(instance);
        assert!(!dir.exists(), "{} not removed", dir.display());
    }
}

#[test]
fn every_fmu_exports_all_34_functions_and_describes_its_variables() {
    assert_eq!(FUNCTION_NAMES.len(), 34);
    for fmu in open_all() {
        // Fmu::open resolved all 34; check the identification functions answer.
        assert_eq!(fmu.api().version(), "2.0");
        for v in &fmu.description().variables {
            let found = fmu.variable(&v.name).unwrap();
            assert_eq!(found.value_reference, v.value_reference);
            assert_eq!(fmu.vr(&v.name).unwrap(), v.value_reference);
        }
        assert!(matches!(
            fmu.vr("no such variable"),
            Err(HostError::UnknownVariable(_))
        ));
    }
    if let Some(fmu) = open_model("CvsaDamper") {
        let force = fmu.variable("force").unwrap();
        assert_eq!(force.value_reference, 5);
        assert_eq!(
            force.variable_type,
            suspension_fmu::model_description::VariableType::Real
        );
    }
}
