// Starts `semplan lsp` for .spec files; the server does all the work.
"use strict";

const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate() {
  const config = vscode.workspace.getConfiguration("semplan");
  const server = {
    command: config.get("server.command", "semplan"),
    args: config.get("server.args", ["lsp"]),
    transport: TransportKind.stdio,
  };
  const clientOptions = {
    documentSelector: [{ scheme: "file", language: "semplan" }],
    initializationOptions: { semantics: config.get("semantics", "default") },
  };
  client = new LanguageClient("semplan", "semplan language server", server, clientOptions);
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
