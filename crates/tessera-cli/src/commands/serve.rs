//! `tessera serve`: Tessera Studio, the local web app (crates/tessera-web).

use anyhow::Result;
use clap::Args;

/// Arguments of `tessera serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// Port to listen on (0: any free port).
    #[arg(long, default_value_t = 7878)]
    pub port: u16,
    /// Address to listen on. The default serves this machine only; `0.0.0.0` opens the
    /// studio to the network (anyone who can reach it can use it).
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Open the page in the default browser.
    #[arg(long)]
    pub open: bool,
    /// Largest upload, in MB.
    #[arg(long, default_value_t = 256, value_name = "MB")]
    pub max_upload_mb: usize,
    /// Most triangles in a model.
    #[arg(long, default_value_t = 3_000_000)]
    pub max_triangles: usize,
}

/// Runs `tessera serve` until Ctrl-C.
pub fn run(args: &ServeArgs, quiet: bool) -> Result<()> {
    let opts = tessera_web::ServeOptions {
        host: args.host.clone(),
        port: args.port,
        max_upload_bytes: args.max_upload_mb.saturating_mul(1 << 20),
        max_triangles: args.max_triangles,
        ..Default::default()
    };
    let loopback = matches!(args.host.as_str(), "127.0.0.1" | "localhost" | "::1");
    let open = args.open;
    tessera_web::serve(opts, |url| {
        // The address goes to stdout (scripts read it); the rest to stderr.
        println!("Tessera Studio: {url}");
        if !quiet {
            if !loopback {
                eprintln!("warning: listening beyond this machine ({}); anyone who can reach it can use the studio", args.host);
            }
            eprintln!("Press Ctrl-C to stop.");
        }
        if open {
            open_browser(url);
        }
    })?;
    Ok(())
}

fn open_browser(url: &str) {
    let cmd = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    if std::process::Command::new(cmd).arg(url).spawn().is_err() {
        eprintln!("could not open a browser ({cmd}); open {url} yourself");
    }
}
