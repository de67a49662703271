//! The command line: `lsfm render | check | specimen | psf | validate | bench | bench-specimen |
//! bench-transport | slab | dyes | serve | worker | health | bench-service | bench-cluster`.

use crate::files::DataDir;
use crate::job::{self, JobError};
use crate::physics::dye;
use crate::render::Control;
use crate::spec::Limits;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

#[derive(Parser, Debug)]
#[command(
    name = "lsfm",
    version,
    about = "The in silico light sheet fluorescence microscope"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a job spec (JSON) into a directory of EXR sections, previews and spectra.
    Render {
        /// The job spec.
        job: PathBuf,
        /// Output directory (created if needed).
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (default: all cores). The output does not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Keep the sections an earlier, interrupted run of the same job left in --out.
        #[arg(long)]
        resume: bool,
    },
    /// Check a job spec without rendering it: every file it names read, the specimen not
    /// voxelized; prints what the job will take.
    Check { job: PathBuf },
    /// Run the physics checks (docs/physics.md §12) on scenes built for them, and print a table.
    Validate {
        /// Also write validation.json here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Fewer samples (wider tolerances, from the same error estimates): for CI.
        #[arg(long)]
        quick: bool,
    },
    /// Measure the renderer.
    Bench {
        /// Print machine-readable JSON.
        #[arg(long)]
        json: bool,
        /// Smaller problem, for a quick look.
        #[arg(long)]
        quick: bool,
        /// Time to a clean image instead: relative RMS error against a reference and CPU
        /// seconds per sampler and samples per pixel, and the seconds to 1 % error.
        #[arg(long)]
        noise: bool,
        /// The section benchmark in a brain-like scattering medium (μs′ 1 /mm, g 0.9), with
        /// scattering only removing light and with multiple scattering, in one run.
        #[arg(long, conflicts_with = "noise")]
        scattering: bool,
        /// The sampler of the section benchmark (`sampling.sampler`: sobol, the default, or
        /// independent), to compare their CPU per sample in one binary.
        #[arg(long, value_parser = ["sobol", "independent"], default_value = "sobol")]
        sampler: String,
        /// The detection PSF of the section benchmark (`objective.psf`: geometric, the
        /// default, scalar or vectorial), to compare their CPU per sample in one binary.
        #[arg(long, value_parser = ["geometric", "scalar", "vectorial"], default_value = "geometric")]
        psf: String,
        /// With a diffraction PSF: give the objective a design (`objective.design`, a
        /// water-dipping objective) and the block a medium of index 1.45, so the PSF carries
        /// the Gibson–Lanni aberration (docs/physics.md §21).
        #[arg(long)]
        design: bool,
    },
    /// Voxelize a job's specimen only: OME-TIFFs of concentration and labels, and specimen.json.
    Specimen {
        /// The job spec.
        job: PathBuf,
        /// Output directory (created if needed).
        #[arg(long, short)]
        out: PathBuf,
        /// Worker threads (default: all cores). The output does not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Write each channel's effective 3-D detection PSF (the job's NA, immersion index,
    /// dyes, filter, QE, pixel size and z step; `objective.psf` scalar or vectorial; with
    /// `objective.design` the aberrated PSF at the block's centre depth) as psf.ome.tif,
    /// with psf.json (docs/physics.md §16, §21).
    Psf {
        /// The job spec.
        job: PathBuf,
        /// Output directory (created if needed).
        #[arg(long, short)]
        out: PathBuf,
        /// The planes' spacing, µm (above 0, at most 100): default the job's stack step,
        /// or an eighth of the axial FWHM for a single-plane stack.
        #[arg(long, value_name = "UM", allow_negative_numbers = true, value_parser = crate::commands::psf_export::parse_z_step)]
        z_step_um: Option<f64>,
    },
    /// Measure specimen building: voxelizing a cortex-like block, memory of a sparse 1 mm
    /// block, render time of one of its sections.
    BenchSpecimen {
        /// Print machine-readable JSON.
        #[arg(long)]
        json: bool,
        /// Smaller problems, for a quick look.
        #[arg(long)]
        quick: bool,
    },
    /// Total reflectance, total transmittance and absorbed fraction of a plane-parallel
    /// slab under collimated light at normal incidence, each with its standard error, from
    /// the photon-transport kernel (docs/physics.md §14). The result does not depend on the
    /// number of threads.
    Slab {
        /// Single-scattering albedo μs/(μa + μs), 0–1.
        #[arg(long, allow_negative_numbers = true)]
        albedo: f64,
        /// Optical thickness (μa + μs)·d, ≥ 0.
        #[arg(long, allow_negative_numbers = true)]
        optical_thickness: f64,
        /// Henyey–Greenstein anisotropy g, > −1 and < 1.
        #[arg(long, allow_negative_numbers = true)]
        g: f64,
        /// Refractive index of the slab, ≥ 1.
        #[arg(long, allow_negative_numbers = true)]
        n: f64,
        /// Refractive index above the slab (where the light comes from).
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        n_above: f64,
        /// Refractive index below the slab.
        #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
        n_below: f64,
        /// Photons to trace (1e6 or 1000000).
        #[arg(long, default_value = "1000000", value_parser = crate::commands::slab::parse_count)]
        photons: u64,
        /// Seed of the photons' random numbers.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print machine-readable JSON.
        #[arg(long)]
        json: bool,
    },
    /// Measure the photon-transport kernel on MCX's cube60 benchmark: photons per
    /// millisecond per core, the absorbed fraction, the machine.
    BenchTransport {
        /// Photons to trace (1e7 or 10000000).
        #[arg(long, default_value = "10000000", value_parser = crate::commands::slab::parse_count)]
        photons: u64,
        /// Print machine-readable JSON.
        #[arg(long)]
        json: bool,
    },
    /// List the built-in dyes.
    Dyes {
        #[arg(long)]
        json: bool,
    },
    /// Print the service's OpenAPI document (api/openapi.yaml) with the job spec's schemas
    /// generated from the code: `lsfm openapi > api/openapi.yaml` regenerates the file (run
    /// the built binary: through `cargo run` the shell empties the file before the build
    /// that embeds it).
    Openapi,
    /// Run the HTTP render service (queue, workers, durable job store under --data).
    Serve(ServeArgs),
    /// Render sections from the shared queue (`lsfm serve --queue`) until stopped: each
    /// claimed, rendered as `lsfm render` would, and its files written to the store.
    Worker(WorkerArgs),
    /// Exit 0 when a server answers GET /healthz with 200 (a container health check).
    Health {
        #[arg(long, default_value = "127.0.0.1:8080")]
        addr: String,
    },
    /// Measure the render service: submission latency under load, overhead over `render`.
    BenchService {
        /// Smaller problem, for a quick look.
        #[arg(long)]
        quick: bool,
    },
    /// Measure the shared queue: claim + commit throughput of trivial sections by
    /// concurrent claimers, and a real stack rendered by 1 and 2 `lsfm worker --threads 1`
    /// (speed-up, the queue's overhead per section); every commit and output verified.
    BenchCluster(BenchClusterArgs),
}

/// Flags of `lsfm bench-cluster`.
#[derive(clap::Args, Debug)]
pub struct BenchClusterArgs {
    /// The queue: a postgres:// URL of a database with no other running jobs and no
    /// workers (the benchmark's jobs stay in it, done).
    #[arg(long, required_unless_present = "pg_bin", conflicts_with = "pg_bin")]
    pub queue: Option<String>,
    /// Instead of --queue: PostgreSQL's server binaries (initdb, pg_ctl), for a throwaway
    /// cluster on loopback, removed at the end.
    #[arg(long, value_name = "DIR")]
    pub pg_bin: Option<PathBuf>,
    /// Trivial sections of the throughput job.
    #[arg(long, default_value_t = 10_000)]
    pub sections: usize,
    /// Concurrent claimers of the throughput job, each on its own connection.
    #[arg(long, default_value_t = 16)]
    pub claimers: usize,
    /// The job of the scaling part (files it names resolve against its directory).
    /// Default: an embedded scene of --stack-sections sections.
    #[arg(long, value_name = "JOB.json")]
    pub stack: Option<PathBuf>,
    /// Sections of the embedded scene's stack.
    #[arg(long, default_value_t = 40, conflicts_with = "stack")]
    pub stack_sections: usize,
    /// Worker counts of the scaling runs, in order; the speed-up is the last's over the first's.
    #[arg(long, default_value = "1,2", value_parser = crate::commands::bench_cluster::parse_workers)]
    pub workers: std::vec::Vec<usize>,
    /// Print machine-readable JSON (progress goes to stderr).
    #[arg(long)]
    pub json: bool,
}

/// Flags of `lsfm worker`.
#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// The shared queue: a postgres:// URL (also from LSFM_QUEUE).
    #[arg(long, env = "LSFM_QUEUE", hide_env_values = true)]
    pub queue: String,
    /// Where results go, shared with the API: a directory (the `--data` of `lsfm serve
    /// --queue`, mounted on every node; also file:///DIR) or an S3-compatible bucket,
    /// s3://BUCKET/PREFIX (credentials, region and endpoint from the AWS_* environment;
    /// also from LSFM_STORE).
    #[arg(long, env = "LSFM_STORE")]
    pub store: String,
    /// Directory the files a job spec names are read from. Default: STORE/files for a
    /// directory store, ./files for an s3:// one.
    #[arg(long)]
    pub files: Option<PathBuf>,
    /// Render threads (default: all cores). The output does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seconds a claimed section is held without a renewal (renewed every third of it): a
    /// worker that dies is replaced after at most this long.
    #[arg(long, default_value_t = crate::queue::worker::DEFAULT_LEASE.as_secs_f64())]
    pub lease_s: f64,
    /// Serve the worker's GET /healthz and GET /metrics (Prometheus text) on this
    /// HOST:PORT (port 0: any free one, printed at start). Default: not served.
    #[arg(long, value_name = "HOST:PORT")]
    pub metrics_addr: Option<std::net::SocketAddr>,
    /// Exit (0) once nothing could be claimed for this many seconds: for batch jobs
    /// (Slurm, an Indexed Job) that should end when the queue is drained. Default: run
    /// until SIGTERM.
    #[arg(long, value_name = "SECONDS")]
    pub exit_idle_s: Option<f64>,
}

impl WorkerArgs {
    /// The worker configuration, or what is wrong with the flags.
    pub fn config(&self) -> Result<crate::queue::worker::WorkerConfig, String> {
        crate::queue::check_url(&self.queue).map_err(|e| e.to_string())?;
        let store = crate::queue::store::StoreUrl::parse(&self.store).map_err(|e| e.to_string())?;
        let lease = Duration::try_from_secs_f64(self.lease_s)
            .ok()
            .filter(|d| *d >= Duration::from_millis(100))
            .ok_or_else(|| format!("--lease-s: must be ≥ 0.1 seconds, got {}", self.lease_s))?;
        let exit_idle = match self.exit_idle_s {
            None => None,
            Some(s) => Some(
                Duration::try_from_secs_f64(s)
                    .ok()
                    .filter(|d| !d.is_zero())
                    .ok_or_else(|| format!("--exit-idle-s: must be > 0 seconds, got {s}"))?,
            ),
        };
        if self.threads == Some(0) {
            return Err("--threads: must be ≥ 1".into());
        }
        Ok(crate::queue::worker::WorkerConfig {
            queue: self.queue.clone(),
            store,
            files: self.files.clone(),
            threads: self.threads,
            lease,
            metrics_addr: self.metrics_addr,
            exit_idle,
        })
    }
}

/// Flags of `lsfm serve`.
#[derive(clap::Args, Debug)]
pub struct ServeArgs {
    /// Address to listen on.
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub addr: std::net::SocketAddr,
    /// Data directory: the job store (jobs/) lives here.
    #[arg(long, default_value = "lsfm-data")]
    pub data: PathBuf,
    /// Directory the files a job spec names (CSV spectra, curves) are read from; paths may
    /// not leave it. Default: DATA/files.
    #[arg(long)]
    pub files: Option<PathBuf>,
    /// Jobs rendered at once (each one already uses every core).
    #[arg(long, default_value_t = 1)]
    pub workers: usize,
    /// Bearer token required on every /v1 route (also from LSFM_TOKEN).
    #[arg(long, env = "LSFM_TOKEN", hide_env_values = true)]
    pub token: Option<String>,
    /// An origin whose browsers may read jobs' OME-Zarr stores (repeatable; `*` for any).
    /// Without one, no CORS headers are sent
    #[arg(long = "cors-origin")]
    pub cors_origins: Vec<String>,
    /// Jobs waiting in the queue before submissions are refused with 429.
    #[arg(long, default_value_t = crate::service::DEFAULT_MAX_QUEUED)]
    pub max_queued: usize,
    /// Largest request body, in bytes (413 above it).
    #[arg(long, default_value_t = crate::service::DEFAULT_MAX_BODY_BYTES)]
    pub max_body_bytes: usize,
    /// Most connections open at once (also bounded by the descriptor limit); when full, the
    /// connection idle the longest is closed to make room.
    #[arg(long, default_value_t = crate::service::connections::DEFAULT_MAX_CONNECTIONS)]
    pub max_connections: usize,
    /// Seconds a client may take to send a request's headers (idle keep-alive included).
    #[arg(long, default_value_t = crate::service::connections::DEFAULT_HEADER_TIMEOUT.as_secs_f64())]
    pub header_timeout_s: f64,
    /// Most voxels in a job's specimen grid (422 above it).
    #[arg(long, default_value_t = Limits::service().max_voxels)]
    pub max_voxels: u64,
    /// Most samples per job: pixels × samples_per_pixel × sections × channels (422 above it).
    #[arg(long, default_value_t = Limits::service().max_samples)]
    pub max_samples: u64,
    /// Most sensor pixels along either axis (422 above it).
    #[arg(long, default_value_t = Limits::service().max_pixels_per_axis)]
    pub max_pixels_per_axis: u32,
    /// Most sections in a job's stack (422 above it).
    #[arg(long, default_value_t = Limits::service().max_sections)]
    pub max_sections: u32,
    /// Most memory one job's build and render may take, e.g. 8G or 512M (422 with the
    /// estimate above it). Default: half of what the machine has available at start.
    #[arg(long, value_parser = crate::machine::parse_bytes)]
    pub max_memory: Option<u64>,
    /// Delete finished jobs (done, failed, cancelled) this long after they finished: a
    /// number and a unit, s, m, h, d or w (e.g. 7d, 36h). Default: kept.
    #[arg(long, value_name = "AGE", value_parser = crate::service::retention::parse_age)]
    pub retain_age: Option<Duration>,
    /// Delete the oldest finished jobs while the store takes more than this: bytes, or a
    /// number with K, M, G or T (powers of 1024; e.g. 50G). Queued and running jobs are
    /// never deleted. Default: no limit.
    #[arg(long, value_name = "SIZE", value_parser = crate::machine::parse_bytes)]
    pub retain_size: Option<u64>,
    /// Put jobs' sections on this shared queue (a postgres:// URL; also from LSFM_QUEUE)
    /// for `lsfm worker --store DATA` processes to render, instead of rendering here.
    /// --workers is then the number of jobs submitted to this node that run on the queue
    /// at once (the rest wait there, in order, visible to every API node).
    #[arg(long, env = "LSFM_QUEUE", hide_env_values = true)]
    pub queue: Option<String>,
    /// With --queue: claims a section may have before it fails its job.
    #[arg(long, default_value_t = crate::service::DEFAULT_MAX_ATTEMPTS)]
    pub max_attempts: u32,
    /// With --queue: the workers' --store (a directory, file:///DIR or
    /// s3://BUCKET/PREFIX, credentials from the AWS_* environment; also from LSFM_STORE).
    /// Unless it is --data itself, each committed section's files are mirrored from it
    /// into --data before they are served. Default: --data.
    #[arg(long, env = "LSFM_STORE")]
    pub store: Option<String>,
}

impl ServeArgs {
    /// The service configuration these flags describe.
    pub fn config(&self) -> crate::service::Config {
        let mut c = crate::service::Config::new(self.addr, &self.data);
        c.files = self.files.clone();
        c.workers = self.workers.max(1);
        c.token = self.token.clone();
        c.cors_origins = self.cors_origins.clone();
        c.max_queued = self.max_queued;
        c.max_body_bytes = self.max_body_bytes;
        c.connections = crate::service::connections::ConnectionLimits {
            // not a duration (negative, NaN): zero, which Config::check refuses
            header_timeout: Duration::try_from_secs_f64(self.header_timeout_s)
                .unwrap_or(Duration::ZERO),
            max_connections: self.max_connections,
        };
        c.limits = Limits {
            max_voxels: self.max_voxels,
            max_samples: self.max_samples,
            max_pixels_per_axis: self.max_pixels_per_axis,
            max_sections: self.max_sections,
            max_memory_bytes: self.max_memory.unwrap_or(c.limits.max_memory_bytes),
        };
        c.retention = crate::service::retention::Retention {
            max_age: self.retain_age,
            max_bytes: self.retain_size,
        };
        c.queue = self.queue.clone();
        c.max_attempts = self.max_attempts;
        c.store = self.store.clone();
        c
    }
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    init_tracing(match cli.command {
        Command::Serve(_) | Command::Worker(_) => "info",
        _ => "warn",
    });
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Logs to stderr, filtered by RUST_LOG (default `default`).
pub fn init_tracing(default: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .try_init();
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Render {
            job,
            out,
            threads,
            resume,
        } => render(&job, &out, threads, resume),
        Command::Check { job } => {
            let text = std::fs::read_to_string(&job)
                .map_err(|e| anyhow::anyhow!("{}: {e}", job.display()))?;
            match job::check(&text, &local_limits(), &data_dir_of(&job)) {
                Ok(c) => {
                    println!(
                        "{}: valid: {} sections × {} channels, {}×{} pixels, {} samples per pixel",
                        job.display(),
                        c.spec.stack.positions().len(),
                        c.optics.channels.len(),
                        c.optics.objective.width,
                        c.optics.objective.height,
                        c.spec.sampling.samples_per_pixel
                    );
                    print!("{}", estimate_lines(&c.estimate));
                    for w in &c.warnings {
                        eprintln!("warning: {w}");
                    }
                    Ok(ExitCode::SUCCESS)
                }
                Err(e) => Ok(report_bad_job(&job, &e)),
            }
        }
        Command::Validate { out, quick } => {
            let report = crate::commands::checks::run_all(quick);
            print!("{}", report.table());
            if let Some(dir) = out {
                std::fs::create_dir_all(&dir)?;
                crate::output::write_atomic(
                    &dir.join("validation.json"),
                    &serde_json::to_vec_pretty(&report.json())?,
                )?;
            }
            Ok(if report.all_pass() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Bench {
            json,
            quick,
            noise: true,
            ..
        } => {
            let v = crate::commands::bench_noise::run(quick);
            if json {
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                print!("{}", crate::commands::bench_noise::text(&v));
            }
            Ok(if v.get("error").is_some() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Bench {
            json,
            quick,
            scattering: true,
            ..
        } => {
            let v = crate::commands::bench_scattering::run(quick);
            if json {
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                print!("{}", crate::commands::bench_scattering::text(&v));
            }
            Ok(if v.get("error").is_some() {
                ExitCode::FAILURE
            } else {
                ExitCode::SUCCESS
            })
        }
        Command::Bench {
            json,
            quick,
            sampler,
            psf,
            design,
            ..
        } => {
            let r = crate::commands::bench::run(quick, &sampler, &psf, design);
            if json {
                println!("{}", serde_json::to_string_pretty(&r.json())?);
            } else {
                print!("{}", r.text());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Serve(args) => {
            let config = args.config();
            if let Err(e) = config.check() {
                eprintln!("error: {e}");
                return Ok(ExitCode::from(2));
            }
            crate::service::serve_blocking(config)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Worker(args) => {
            let config = match args.config() {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return Ok(ExitCode::from(2));
                }
            };
            crate::queue::worker::run_blocking(config)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Health { addr } => Ok(
            if crate::service::probe_health(&addr, Duration::from_secs(3)) {
                ExitCode::SUCCESS
            } else {
                eprintln!("unhealthy: no 200 from http://{addr}/healthz");
                ExitCode::from(1)
            },
        ),
        Command::BenchCluster(a) => {
            use crate::commands::bench_cluster::{run, text, Options};
            let o = Options {
                queue: a.queue,
                pg_bin: a.pg_bin,
                sections: a.sections,
                claimers: a.claimers,
                stack: a.stack,
                stack_sections: a.stack_sections,
                workers: a.workers,
            };
            match run(&o) {
                Ok(v) if a.json => println!("{}", serde_json::to_string_pretty(&v)?),
                Ok(v) => print!("{}", text(&v)),
                Err(e) => {
                    eprintln!("error: {e}");
                    return Ok(ExitCode::from(e.exit_code()));
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::BenchService { quick } => {
            let r = crate::commands::bench_service::run(quick)?;
            println!("{}", serde_json::to_string_pretty(&r)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Specimen { job, out, threads } => specimen(&job, &out, threads),
        Command::Psf {
            job,
            out,
            z_step_um,
        } => psf(&job, &out, z_step_um),
        Command::BenchSpecimen { json, quick } => {
            let r = crate::commands::bench_specimen::run(quick);
            if json {
                println!("{}", serde_json::to_string_pretty(&r.json())?);
            } else {
                print!("{}", r.text());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Slab {
            albedo,
            optical_thickness,
            g,
            n,
            n_above,
            n_below,
            photons,
            seed,
            json,
        } => {
            let params = crate::physics::transport::slab::SlabParams {
                albedo,
                optical_thickness,
                g,
                n,
                n_above,
                n_below,
            };
            match crate::commands::slab::run(params, photons, seed) {
                Ok(r) => {
                    if json {
                        println!("{}", serde_json::to_string_pretty(&r.json())?);
                    } else {
                        print!("{}", r.text());
                    }
                    Ok(ExitCode::SUCCESS)
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    Ok(ExitCode::from(2))
                }
            }
        }
        Command::BenchTransport { photons, json } => {
            if !(2..=crate::commands::slab::MAX_PHOTONS).contains(&photons) {
                eprintln!(
                    "error: --photons: must be within 2–{}, got {photons}",
                    crate::commands::slab::MAX_PHOTONS
                );
                return Ok(ExitCode::from(2));
            }
            let v = crate::commands::bench_transport::run(photons);
            if json {
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                print!("{}", crate::commands::bench_transport::text(&v));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Openapi => {
            print!(
                "{}",
                crate::service::openapi::document(crate::service::openapi::COMMITTED)?
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Dyes { json } => {
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&crate::output::dye_table::json())?
                );
            } else {
                println!(
                    "{:<15} {:<10} {:>8} {:>8} {:>9} {:>5} {:>11}",
                    "name", "aliases", "ex_peak", "em_peak", "ε", "φ", "brightness"
                );
                for d in dye::builtin() {
                    println!(
                        "{:<15} {:<10} {:>5} nm {:>5} nm {:>9} {:>5} {:>11.1}",
                        d.name,
                        d.aliases.join(","),
                        d.excitation.peak_nm(),
                        d.emission.peak_nm(),
                        d.epsilon,
                        d.phi,
                        d.brightness()
                    );
                }
                println!("ε in M⁻¹cm⁻¹ at the excitation peak; brightness = ε·φ/1000 (mM⁻¹cm⁻¹)");
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `lsfm check`'s account of what a job will take.
fn estimate_lines(e: &job::Estimate) -> String {
    use crate::machine::format_bytes;
    let threads = rayon::current_num_threads();
    let files = if e.grid_from_spec_alone {
        ""
    } else {
        " (objects from files counted as the whole block)"
    };
    format!(
        "  voxels: {}\n  memory: peak ≤ {}: grid {} to {}{files}, sheet field {}, film {}, PSF tables {}\n  \
         samples: {} (about {:.1} s on {threads} threads at {} ns per sample)\n",
        e.voxels,
        format_bytes(e.peak_bytes_at_most()),
        format_bytes(e.grid_bytes_at_least),
        format_bytes(e.grid_bytes_at_most),
        format_bytes(e.field_bytes),
        format_bytes(e.film_bytes),
        format_bytes(e.psf_bytes),
        e.samples,
        e.seconds(threads),
        job::estimate::NS_PER_SAMPLE,
    )
}

/// The limits of a job run here: the formats' bounds, and the memory the machine has left.
fn local_limits() -> Limits {
    Limits {
        max_memory_bytes: crate::machine::available_memory().unwrap_or(u64::MAX),
        ..Limits::local()
    }
}

/// Files named in a CLI job resolve against the job file's directory.
fn data_dir_of(job: &Path) -> DataDir {
    let root = job.parent().map(Path::to_path_buf).unwrap_or_default();
    DataDir {
        root,
        confined: false,
    }
}

fn specimen(job_path: &Path, out: &Path, threads: Option<usize>) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(job_path)
        .map_err(|e| anyhow::anyhow!("{}: {e}", job_path.display()))?;
    let spec = match crate::spec::load(&text, &local_limits()) {
        Ok(s) => s,
        Err(e) => return Ok(report_bad_job(job_path, &JobError::Spec(e))),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let data = data_dir_of(job_path);
    match pool.install(|| crate::commands::specimen::export(&spec, &data, out)) {
        Ok(summary) => {
            println!(
                "{}: {} × {} × {} voxels of {} µm, {} bricks present ({:.1} MiB), {} labels, {} neurons; voxelized in {:.2} s; files in {}",
                spec.name,
                summary["dims"][0],
                summary["dims"][1],
                summary["dims"][2],
                summary["voxel_size_um"],
                summary["bricks_present"],
                summary["memory_bytes"].as_f64().unwrap_or(0.0) / 1048576.0,
                summary["labels"].as_array().map_or(0, Vec::len),
                summary["neurons"].as_array().map_or(0, Vec::len),
                summary["voxelize_seconds"].as_f64().unwrap_or(0.0),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(crate::commands::specimen::ExportError::Build(b)) => {
            Ok(report_bad_job(job_path, &JobError::Build(b)))
        }
        Err(e @ crate::commands::specimen::ExportError::NoRoom { .. }) => {
            eprintln!("error: {}: {e}", job_path.display());
            Ok(ExitCode::from(2))
        }
        Err(e) => Err(e.into()),
    }
}

fn psf(job_path: &Path, out: &Path, z_step_um: Option<f64>) -> anyhow::Result<ExitCode> {
    use crate::commands::psf_export::{export, PsfExportError};
    let text = std::fs::read_to_string(job_path)
        .map_err(|e| anyhow::anyhow!("{}: {e}", job_path.display()))?;
    let spec = match crate::spec::load(&text, &local_limits()) {
        Ok(s) => s,
        Err(e) => return Ok(report_bad_job(job_path, &JobError::Spec(e))),
    };
    match export(&spec, &data_dir_of(job_path), out, z_step_um) {
        Ok(s) => {
            for c in s["channels"].as_array().into_iter().flatten() {
                println!(
                    "{}: {} PSF, lateral FWHM {:.3} µm, axial FWHM {:.3} µm",
                    c["name"].as_str().unwrap_or(""),
                    s["model"].as_str().unwrap_or(""),
                    c["lateral_fwhm_um"].as_f64().unwrap_or(0.0),
                    c["axial_fwhm_um"].as_f64().unwrap_or(0.0)
                );
            }
            println!(
                "{} × {} × {} voxels of {:.4} × {:.4} × {:.4} µm in {}",
                s["size"][0],
                s["size"][1],
                s["size"][2],
                s["pixel_size_um"].as_f64().unwrap_or(0.0),
                s["pixel_size_um"].as_f64().unwrap_or(0.0),
                s["z_step_um"].as_f64().unwrap_or(0.0),
                out.join("psf.ome.tif").display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(PsfExportError::Build(b)) => Ok(report_bad_job(job_path, &JobError::Build(b))),
        Err(e) => Err(e.into()),
    }
}

fn report_bad_job(job: &Path, e: &JobError) -> ExitCode {
    eprintln!("error: {} is not a valid job:", job.display());
    for issue in e.issues() {
        eprintln!("  {issue}");
    }
    ExitCode::from(2)
}

fn render(
    job_path: &Path,
    out: &Path,
    threads: Option<usize>,
    resume: bool,
) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(job_path)
        .map_err(|e| anyhow::anyhow!("{}: {e}", job_path.display()))?;
    let mut job = match job::prepare(&text, &local_limits(), &data_dir_of(job_path)) {
        Ok(j) => j,
        Err(e) => return Ok(report_bad_job(job_path, &e)),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    let ctl = Control::default();
    let total = job.scene.sections_z.len();
    println!(
        "{}: {} sections × {} channels, {}×{} pixels, {} samples per pixel, {} threads → {}",
        job.spec.name,
        total,
        job.scene.channels.len(),
        job.scene.objective.width,
        job.scene.objective.height,
        job.scene.samples_per_pixel,
        pool.current_num_threads(),
        out.display()
    );
    for w in &job.scene.warnings {
        eprintln!("warning: {w}");
    }
    let bar = progress_bar(&ctl);
    let t0 = Instant::now();
    let result = pool.install(|| {
        job::run_to_dir(&mut job, out, &ctl, resume, |r| {
            let detail: Vec<String> = r
                .channels
                .iter()
                .map(|c| {
                    format!(
                        "{} {:.4e} e⁻ (emitted {:.4e} photons)",
                        c.name, c.detected_photoelectrons, c.emitted_photons
                    )
                })
                .collect();
            let line = format!(
                "section {:>4}/{total} z {:>8.2} µm  {}  {:.2} s",
                r.index + 1,
                r.z_um,
                detail.join(", "),
                r.seconds
            );
            match &bar {
                Some((b, _)) => b.println(line),
                None => println!("{line}"),
            }
            for w in r.channels.iter().flat_map(|c| &c.warnings) {
                eprintln!("warning: {w}");
            }
        })
    });
    if let Some((b, stop)) = bar {
        stop.store(true, Ordering::Relaxed);
        b.finish_and_clear();
    }
    match result {
        Ok(w) => {
            println!(
                "done: {} sections in {:.2} s; files in {}",
                w.report.sections.len(),
                t0.elapsed().as_secs_f64(),
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        Err(e) if e.is_input_error() => Ok(report_bad_job(job_path, &e)),
        Err(e) => Err(e.into()),
    }
}

type Bar = (
    indicatif::ProgressBar,
    std::sync::Arc<std::sync::atomic::AtomicBool>,
);

/// A progress bar over samples on a terminal (none when stderr is not one).
fn progress_bar(ctl: &Control) -> Option<Bar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {percent:>3}% {msg} [{elapsed_precise} < {eta_precise}]",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let (b, s, p) = (bar.clone(), stop.clone(), ctl.progress.clone());
    std::thread::spawn(move || {
        while !s.load(Ordering::Relaxed) {
            b.set_position((p.fraction() * 1000.0) as u64);
            b.set_message(format!(
                "section {}/{}",
                p.sections_done.load(Ordering::Relaxed),
                p.sections_total.load(Ordering::Relaxed)
            ));
            std::thread::sleep(Duration::from_millis(100));
        }
    });
    Some((bar, stop))
}
