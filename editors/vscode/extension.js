// The ucc extension's code: starts the language server (`ucc lsp`, docs/editors.md)
// for .uc files.  The command is the setting ucc.server.command.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function activate() {
  const [command, ...args] = vscode.workspace.getConfiguration("ucc").get("server.command");
  client = new LanguageClient("ucc", "ucc lsp", { command, args },
                              { documentSelector: [{ scheme: "file", language: "uc" }] });
  return client.start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
