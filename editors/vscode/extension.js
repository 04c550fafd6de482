// The VS Code client of the .mg language server: starts `mgc lsp` (or the command in the setting
// `mg.server.command`) over stdio for every .mg file.
"use strict";
const vscode = require("vscode");
const { LanguageClient, TransportKind } = require("vscode-languageclient/node");

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration("mg").get("server.command", ["mgc", "lsp"]);
  const server = { command: command[0], args: command.slice(1), transport: TransportKind.stdio };
  client = new LanguageClient("mg", "Motion Grammar language server", server, {
    documentSelector: [{ scheme: "file", language: "mg" }, { scheme: "untitled", language: "mg" }],
  });
  context.subscriptions.push({ dispose: () => client && client.stop() });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
