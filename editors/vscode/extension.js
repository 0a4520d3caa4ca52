// The VS Code client of the mbdc language server: it starts `mbdc lsp` (the executable named
// by the setting `mbdc.path`) for .mbd files and talks to it over standard input and output.
'use strict';

const vscode = require('vscode');
const { LanguageClient, TransportKind } = require('vscode-languageclient/node');

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration('mbdc').get('path') || 'mbdc';
  const serverOptions = { command, args: ['lsp'], transport: TransportKind.stdio };
  const clientOptions = {
    documentSelector: [
      { scheme: 'file', language: 'mbd' },
      { scheme: 'untitled', language: 'mbd' },
    ],
  };
  client = new LanguageClient('mbdc', 'mbdc language server', serverOptions, clientOptions);
  context.subscriptions.push(client);
  client.start().catch((e) => {
    vscode.window.showErrorMessage(`mbdc: cannot start \`${command} lsp\` (${e.message}); set "mbdc.path" to the mbdc executable.`);
  });
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };
